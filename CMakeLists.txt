cmake_minimum_required(VERSION 3.20)
project(skywatch VERSION 0.1.0 LANGUAGES CXX)

# ---- options -------------------------------------------------------------
option(SKYWATCH_WERROR "Treat warnings as errors (on in CI)" OFF)
option(SKYWATCH_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SKYWATCH_BUILD_TESTS "Build unit and integration tests" ON)
option(SKYWATCH_BUILD_BENCHMARKS "Build Google Benchmark targets" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SkywatchHelpers)

# ---- dependencies (all from Debian, see deploy/install-deps.sh) ----------
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc calib3d videoio imgcodecs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
if(SKYWATCH_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()
if(SKYWATCH_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# ---- layers: engine <- db, server ----------------------------------------
add_subdirectory(engine)
add_subdirectory(db)
add_subdirectory(server)
if(SKYWATCH_BUILD_TESTS)
  add_subdirectory(tests)
endif()
