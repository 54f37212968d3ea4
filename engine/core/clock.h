#pragma once
// The engine's host clocks, in int64 nanoseconds (docs/conventions.md):
// capture stamps, stage times, latencies and deadlines all read these.
#include "engine/core/types.h"

namespace skywatch {

// Steady (monotonic) host clock in nanoseconds: stage times, arrival stamps,
// latencies, deadlines.
TimeNs SteadyNowNs();
// CPU time consumed so far by the calling thread (CLOCK_THREAD_CPUTIME_ID):
// a stage's own cost, apart from the time it waited for a core.
TimeNs ThreadCpuNs();

}  // namespace skywatch
