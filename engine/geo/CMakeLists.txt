# Geo-referencing: the site frame (local ENU at the rig's site origin) and
# WGS84, through GeographicLib (Debian libgeographiclib-dev: a find module,
# no CMake config package).
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
skywatch_library(geo
  SOURCES site_frame.cc geo_track.cc
  DEPS skywatch::core Eigen3::Eigen ${GeographicLib_LIBRARIES})
target_include_directories(skywatch_geo SYSTEM PUBLIC ${GeographicLib_INCLUDE_DIRS})
skywatch_test(geo_test
  SOURCES site_frame_test.cc geo_track_test.cc
  DEPS skywatch::geo)
