# CTest fixture of the track --video tests (tests/pipeline/CMakeLists.txt):
# renders a simulator preset at its own length (`simulate --preset`, as
# issue 8's acceptance says: swarm 10 s, crossing 4 s) or a scenario file
# (`simulate --scenario`, tests/pipeline/scenarios/*.json) once and runs
# `skywatch track --video` on it, so the tests that score the result share
# one render.
#   cmake -DSKYWATCH=path/to/skywatch -DPRESET=swarm -DOUT=dir -P render_track_video.cmake
#   cmake -DSKYWATCH=path/to/skywatch -DSCENARIO=file.json -DOUT=dir [-DDROP_VIDEOS=ON] -P ...
# Writes OUT/sim (simulate's output), OUT/tracks.csv, points.csv, det.csv and
# OUT/track.txt (track's summary line); OUT appears only once complete.
# No option is given: the simulator's cameras are mono visible-light cameras
# and its rig.json says so ("modality": "mono-visible"; the model's weights
# and detector for them: the adaptive radius, docs/classification.md
# "Modalities"), the default path a user runs.
# DROP_VIDEOS: the videos (~45 MB a camera and 100 frames) are deleted once
# tracked, for renders whose tests read only the CSV files.
cmake_minimum_required(VERSION 3.19)
foreach(var SKYWATCH OUT)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "render_track_video.cmake: -D${var}=... is required")
  endif()
endforeach()
if(DEFINED PRESET AND NOT DEFINED SCENARIO)
  set(input --preset "${PRESET}")
elseif(DEFINED SCENARIO AND NOT DEFINED PRESET)
  set(input --scenario "${SCENARIO}")
else()
  message(FATAL_ERROR "render_track_video.cmake: exactly one of -DPRESET=... and -DSCENARIO=... is required")
endif()
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${ARGN}: exit ${rc}: ${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()
set(tmp "${OUT}.partial")
file(REMOVE_RECURSE "${tmp}" "${OUT}")
file(MAKE_DIRECTORY "${tmp}")
run("${SKYWATCH}" simulate ${input} --out "${tmp}/sim")
# One video per camera of the rendered rig (cam1.avi, cam2.avi, ...).
file(GLOB cameras RELATIVE "${tmp}/sim" "${tmp}/sim/*.avi")
list(SORT cameras)
set(videos "")
foreach(file ${cameras})
  string(REGEX REPLACE "\\.avi$" "" cam "${file}")
  list(APPEND videos --video "${cam}=${tmp}/sim/${file}")
endforeach()
run("${SKYWATCH}" track --rig "${tmp}/sim/rig.json" --out "${tmp}/tracks.csv"
    --points-out "${tmp}/points.csv" --detections-out "${tmp}/det.csv" ${videos})
file(WRITE "${tmp}/track.txt" "${out}")
if(DROP_VIDEOS)
  list(TRANSFORM cameras PREPEND "${tmp}/sim/")
  file(REMOVE ${cameras})
endif()
message(STATUS "${out}")
file(RENAME "${tmp}" "${OUT}")
