# Helpers shared by every module's CMakeLists.txt.
#
# skywatch_library(NAME SOURCES ... DEPS ...)
#   One static library per engine folder, target `skywatch_<NAME>`, alias
#   `skywatch::<NAME>`. Only the listed DEPS are linked, so a dependency that
#   points the wrong way is a link error.
# skywatch_test(NAME SOURCES ... DEPS ...)
#   A GoogleTest executable registered with ctest (gtest_discover_tests).
# skywatch_benchmark(NAME SOURCES ... DEPS ...)
#   A Google Benchmark executable (not run by ctest).
# skywatch_fuzzer(NAME SOURCES ... DEPS ...)
#   A libFuzzer target `fuzz_<NAME>` (SKYWATCH_FUZZ=ON, clang), seeds in
#   fuzz/corpus/<NAME>/; run by deploy/fuzz.sh.

set(SKYWATCH_WARNINGS -Wall -Wextra -Wpedantic -Wno-deprecated-declarations)
if(SKYWATCH_WERROR)
  list(APPEND SKYWATCH_WARNINGS -Werror)
endif()
if(SKYWATCH_SANITIZE OR SKYWATCH_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if((SKYWATCH_SANITIZE OR SKYWATCH_TSAN) AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC's manual warns that -fsanitize builds give spurious -Wmaybe-uninitialized
  # (GCC 12 does, inside <regex>'s std::function); the plain build keeps it.
  list(APPEND SKYWATCH_WARNINGS -Wno-maybe-uninitialized)
endif()
if(SKYWATCH_FUZZ)
  # Coverage instrumentation everywhere; only fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(SKYWATCH_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # Asio's handler invocation is bracketed by std::atomic_thread_fence,
    # which TSan does not model; GCC 12 warns (-Wtsan) at every use. The
    # code stays as it ships (no BOOST_ASIO_DISABLE_FENCED_BLOCK): TSan sees
    # the scheduler's mutexes, which order the handlers.
    list(APPEND SKYWATCH_WARNINGS -Wno-tsan)
  endif()
endif()

# Debug sections compressed (zlib) in every object and executable: the trees
# of the README's test command (build/ci, the clang tree) hold ~100 static
# test and fuzz executables with full debug information, and a CI run once
# failed on a full disk while linking (docs/reliability.md "Disk"). gdb,
# addr2line and the sanitizers' symbolizer read compressed sections.
option(SKYWATCH_COMPRESS_DEBUG "Compress debug sections (-gz)" ON)
if(SKYWATCH_COMPRESS_DEBUG)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-gz SKYWATCH_HAVE_GZ)
  if(SKYWATCH_HAVE_GZ)
    add_compile_options(-gz)
    add_link_options(-gz)
  endif()
endif()

# Line tables only (-g1: file, line and function of every instruction, no
# variables or types): enough for the sanitizers' and a crash's stack traces,
# and ~25-30 % less compile time than -g on this code (docs/reliability.md
# "Disk" and "Sanitizers"). The README's test command builds its trees so;
# a developer's tree keeps full debug information for gdb.
option(SKYWATCH_LINE_TABLES_ONLY "Debug information as line tables only (-g1)" OFF)
if(SKYWATCH_LINE_TABLES_ONLY)
  add_compile_options(-g1)
endif()

set(SKYWATCH_SOURCE_ROOT ${CMAKE_SOURCE_DIR})
set(SKYWATCH_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared CACHE PATH "shared/ folder with spec, reference and real data")

function(skywatch_library NAME)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(skywatch_${NAME} STATIC ${ARG_SOURCES})
  add_library(skywatch::${NAME} ALIAS skywatch_${NAME})
  target_include_directories(skywatch_${NAME} PUBLIC ${SKYWATCH_SOURCE_ROOT})
  target_compile_options(skywatch_${NAME} PRIVATE ${SKYWATCH_WARNINGS})
  target_link_libraries(skywatch_${NAME} PUBLIC ${ARG_DEPS})
endfunction()

# The paths a test (or a benchmark sharing a test's fixtures, e.g.
# tests/scaleout/test_broker.h's TestDir) is compiled with: the shared data,
# the skywatch binary and the tests' temporary folder.
function(skywatch_test_paths NAME)
  target_compile_definitions(${NAME} PRIVATE
    SKYWATCH_SHARED_DIR="${SKYWATCH_SHARED_DIR}"
    SKYWATCH_BINARY="$<TARGET_FILE_DIR:skywatch>/skywatch"
    SKYWATCH_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")
endfunction()

function(skywatch_test NAME)
  if(NOT SKYWATCH_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PROPERTIES" ${ARGN})
  add_executable(${NAME} ${ARG_SOURCES})
  target_compile_options(${NAME} PRIVATE ${SKYWATCH_WARNINGS})
  target_include_directories(${NAME} PRIVATE ${SKYWATCH_SOURCE_ROOT})
  target_link_libraries(${NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  if(SKYWATCH_TSAN)
    target_sources(${NAME} PRIVATE ${SKYWATCH_SOURCE_ROOT}/tests/testing/tsan_opencv_one_thread.cc)
    target_link_libraries(${NAME} PRIVATE opencv_core)
  endif()
  skywatch_test_paths(${NAME})
  include(GoogleTest)
  # PROPERTIES: extra CTest properties of every discovered test (e.g.
  # FIXTURES_REQUIRED name). Every test is labelled with its executable's name,
  # so a job selects executables with `ctest -L` (deploy/sanitize.sh).
  gtest_discover_tests(${NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${NAME}
    ${ARG_PROPERTIES})
endfunction()

function(skywatch_benchmark NAME)
  if(NOT SKYWATCH_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${NAME} ${ARG_SOURCES})
  target_compile_options(${NAME} PRIVATE ${SKYWATCH_WARNINGS})
  target_include_directories(${NAME} PRIVATE ${SKYWATCH_SOURCE_ROOT})
  target_link_libraries(${NAME} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  skywatch_test_paths(${NAME})
endfunction()

function(skywatch_fuzzer NAME)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(fuzz_${NAME} ${ARG_SOURCES})
  target_include_directories(fuzz_${NAME} PRIVATE ${SKYWATCH_SOURCE_ROOT})
  target_link_libraries(fuzz_${NAME} PRIVATE ${ARG_DEPS})
  target_link_options(fuzz_${NAME} PRIVATE -fsanitize=fuzzer)
endfunction()
