#include "engine/pipeline/stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace skywatch {

TimingRecorder::TimingRecorder(int window)
    : durations_(static_cast<size_t>(std::max(window, 2))),
      ends_(static_cast<size_t>(std::max(window, 2))) {}

void TimingRecorder::Record(TimeNs duration, TimeNs end) {
  std::lock_guard<std::mutex> lock(mutex_);
  durations_[next_] = duration;
  ends_[next_] = end;
  next_ = (next_ + 1) % static_cast<int>(durations_.size());
  filled_ = std::min(filled_ + 1, static_cast<int>(durations_.size()));
  ++count_;
  sum_ms_ += static_cast<double>(duration) * 1e-6;
}

void TimingRecorder::Record(TimeNs duration, TimeNs end, TimeNs cpu) {
  Record(duration, end);
  std::lock_guard<std::mutex> lock(mutex_);
  ++cpu_count_;
  cpu_sum_ms_ += static_cast<double>(cpu) * 1e-6;
}

TimingSummary TimingRecorder::Summary() const {
  std::vector<TimeNs> window;
  TimeNs first_end = 0, last_end = 0;
  TimingSummary summary;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    summary.count = count_;
    if (count_ == 0) return summary;
    summary.mean_ms = sum_ms_ / static_cast<double>(count_);
    if (cpu_count_ > 0) summary.cpu_mean_ms = cpu_sum_ms_ / static_cast<double>(cpu_count_);
    const int size = static_cast<int>(durations_.size());
    const int oldest = filled_ < size ? 0 : next_;
    const int newest = (next_ - 1 + size) % size;
    first_end = ends_[oldest];
    last_end = ends_[newest];
    window.reserve(filled_);
    for (int i = 0; i < filled_; ++i) window.push_back(durations_[(oldest + i) % size]);
    // The window's slowest samples; ties keep the earlier one first.
    std::vector<int> order(static_cast<size_t>(filled_));
    for (int i = 0; i < filled_; ++i) order[static_cast<size_t>(i)] = i;
    const auto slowest = order.begin() + std::min(filled_, TimingSummary::kSlowest);
    std::partial_sort(order.begin(), slowest, order.end(), [&window](int a, int b) {
      return window[static_cast<size_t>(a)] > window[static_cast<size_t>(b)] ||
             (window[static_cast<size_t>(a)] == window[static_cast<size_t>(b)] && a < b);
    });
    for (auto it = order.begin(); it != slowest; ++it)
      summary.slowest.push_back({count_ - filled_ + *it,
                                 ends_[static_cast<size_t>((oldest + *it) % size)],
                                 static_cast<double>(window[static_cast<size_t>(*it)]) * 1e-6});
  }
  // pXX: the smallest sample with at least XX% of the window at or below it.
  const auto percentile = [&window](double p) {
    const size_t rank = static_cast<size_t>(std::max<long>(
        0, static_cast<long>(std::ceil(p * static_cast<double>(window.size()))) - 1));
    std::nth_element(window.begin(), window.begin() + static_cast<long>(rank), window.end());
    return static_cast<double>(window[rank]) * 1e-6;
  };
  summary.p50_ms = percentile(0.50);
  summary.p99_ms = percentile(0.99);
  summary.max_ms = static_cast<double>(*std::max_element(window.begin(), window.end())) * 1e-6;
  if (window.size() >= 2 && last_end > first_end) {
    summary.rate_hz =
        static_cast<double>(window.size() - 1) / (static_cast<double>(last_end - first_end) * 1e-9);
  }
  return summary;
}

void TimingRecorder::Reset() {
  std::lock_guard<std::mutex> lock(mutex_);
  next_ = filled_ = 0;
  count_ = 0;
  sum_ms_ = 0;
  cpu_count_ = 0;
  cpu_sum_ms_ = 0;
}

const char* CameraStateName(CameraState state) {
  switch (state) {
    case CameraState::kStarting:
      return "starting";
    case CameraState::kUp:
      return "ok";
    case CameraState::kDown:
      return "offline";
    case CameraState::kEnded:
      return "ended";
  }
  return "?";
}

std::string FormatStats(const PipelineStats& stats) {
  std::ostringstream out;
  char line[256];
  std::snprintf(
      line, sizeof(line),
      "frame sets %lld (complete %lld, partial %lld, dropped %lld), %.1f sets/s, "
      "latency mean %.2f ms p99 %.2f ms\n",
      static_cast<long long>(stats.frame_sets), static_cast<long long>(stats.complete_sets),
      static_cast<long long>(stats.partial_sets), static_cast<long long>(stats.dropped_sets),
      stats.frame_sets_per_s, stats.latency.mean_ms, stats.latency.p99_ms);
  out << line;
  std::snprintf(line, sizeof(line), "%-22s %9s %9s %9s %9s %8s %7s %s\n", "stage", "items",
                "mean_ms", "p99_ms", "rate_hz", "drops", "queue", "policy");
  out << line;
  for (const StageStats& s : stats.stages) {
    std::snprintf(line, sizeof(line), "%-22s %9lld %9.3f %9.3f %9.1f %8lld %3d/%-3d %s\n",
                  s.name.c_str(), static_cast<long long>(s.timing.count), s.timing.mean_ms,
                  s.timing.p99_ms, s.timing.rate_hz, static_cast<long long>(s.drops), s.queue_depth,
                  s.queue_capacity, s.queue_policy.c_str());
    out << line;
  }
  for (const CameraHealthStats& c : stats.cameras) {
    std::snprintf(line, sizeof(line),
                  "camera %-30s %-8s %6.1f fps frames %lld drops %lld late %lld missing %lld "
                  "faults %lld age %.2f s\n",
                  c.name.c_str(), CameraStateName(c.state), c.fps, static_cast<long long>(c.frames),
                  static_cast<long long>(c.drops), static_cast<long long>(c.late),
                  static_cast<long long>(c.missing), static_cast<long long>(c.faults),
                  c.last_frame_age_s);
    out << line;
    if (!c.last_error.empty()) out << "       last error: " << c.last_error << "\n";
  }
  return out.str();
}

}  // namespace skywatch
