# CTest fixture of the track --video tests (tests/pipeline/CMakeLists.txt):
# renders the swarm preset shortened to 4 s once and runs `skywatch track
# --video` on it, so the tests that score the result share one render.
#   cmake -DSKYWATCH=path/to/skywatch -DOUT=dir -P render_track_video.cmake
# Writes OUT/sim (simulate's output), OUT/tracks.csv, points.csv, det.csv and
# OUT/track.txt (track's summary line); OUT appears only once complete.
cmake_minimum_required(VERSION 3.19)
foreach(var SKYWATCH OUT)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "render_track_video.cmake: -D${var}=... is required")
  endif()
endforeach()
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
run("${SKYWATCH}" simulate --print-preset swarm)
string(JSON scenario SET "${out}" duration_s 4)
file(WRITE "${tmp}/swarm4s.json" "${scenario}")
run("${SKYWATCH}" simulate --scenario "${tmp}/swarm4s.json" --out "${tmp}/sim")
set(videos "")
foreach(cam cam1 cam2 cam3 cam4)
  list(APPEND videos --video "${cam}=${tmp}/sim/${cam}.avi")
endforeach()
run("${SKYWATCH}" track --rig "${tmp}/sim/rig.json" --out "${tmp}/tracks.csv"
    --points-out "${tmp}/points.csv" --detections-out "${tmp}/det.csv" --adaptive-radius ${videos})
file(WRITE "${tmp}/track.txt" "${out}")
message(STATUS "${out}")
file(RENAME "${tmp}" "${OUT}")
