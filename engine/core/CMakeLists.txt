skywatch_library(core
  SOURCES atomic_file.cc clock.cc csv_reader.cc modality.cc stoppable_thread.cc utf8.cc
  DEPS Threads::Threads)
# observation.h, types.h, error.h are header-only value types.
skywatch_test(core_test
  SOURCES atomic_file_test.cc clock_test.cc csv_reader_test.cc log_line_test.cc modality_test.cc
          stoppable_thread_test.cc utf8_test.cc
  DEPS skywatch::core)
