#pragma once

// Hand-offs ThreadSanitizer cannot see. TSan orders memory by the
// synchronisation it intercepts (pthread, atomics); a library that is not
// instrumented and hands data between its threads by other means (GLib's
// futex-based GAsyncQueue inside Aravis) looks like a race on every access
// to that data. `TsanIgnoredAccesses` marks one such access in our code: while
// it lives, TSan neither checks nor records this thread's reads and writes
// (interceptors such as memcpy included). In every other build it is nothing.
// Keep its scopes to the data the library handed over: what is ignored
// cannot be found either.

#if defined(__SANITIZE_THREAD__)
#define SKYWATCH_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define SKYWATCH_TSAN 1
#endif
#endif

#ifdef SKYWATCH_TSAN
extern "C" void AnnotateIgnoreReadsBegin(const char* file, int line);
extern "C" void AnnotateIgnoreReadsEnd(const char* file, int line);
extern "C" void AnnotateIgnoreWritesBegin(const char* file, int line);
extern "C" void AnnotateIgnoreWritesEnd(const char* file, int line);
#endif

namespace skywatch {

#ifdef SKYWATCH_TSAN
inline constexpr bool kThreadSanitizerBuild = true;
#else
inline constexpr bool kThreadSanitizerBuild = false;
#endif

class TsanIgnoredAccesses {
 public:
#ifdef SKYWATCH_TSAN
  TsanIgnoredAccesses() {
    AnnotateIgnoreReadsBegin(__FILE__, __LINE__);
    AnnotateIgnoreWritesBegin(__FILE__, __LINE__);
  }
  ~TsanIgnoredAccesses() {
    AnnotateIgnoreWritesEnd(__FILE__, __LINE__);
    AnnotateIgnoreReadsEnd(__FILE__, __LINE__);
  }
#else
  // User-provided, so that a scope holding only this is not an unused
  // variable to the compiler.
  TsanIgnoredAccesses() {}   // NOLINT(modernize-use-equals-default)
  ~TsanIgnoredAccesses() {}  // NOLINT(modernize-use-equals-default)
#endif
  TsanIgnoredAccesses(const TsanIgnoredAccesses&) = delete;
  TsanIgnoredAccesses& operator=(const TsanIgnoredAccesses&) = delete;
};

}  // namespace skywatch
