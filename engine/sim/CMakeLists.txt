# The presets are data files (engine/sim/presets/, docs/simulator.md
# "Presets"), embedded into the library as string literals at build time.
# SIM_PRESETS is the PresetNames() order; SIM_PRESET_PARTS are "@include"
# targets shared by presets.
set(SIM_PRESETS demo crossing swarm calibration-flight weather mixed)
set(SIM_PRESET_PARTS lens/kb160-1024 rig/crossing)
set(SIM_PRESET_FILES ${SIM_PRESETS} ${SIM_PRESET_PARTS})
set(SIM_PRESET_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/embed_presets.cmake)
foreach(name IN LISTS SIM_PRESET_FILES)
  list(APPEND SIM_PRESET_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/presets/${name}.json)
endforeach()
string(REPLACE ";" "," SIM_PRESET_FILES_ARG "${SIM_PRESET_FILES}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/preset_files.cc
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/presets
          "-DFILES=${SIM_PRESET_FILES_ARG}" -DOUT=${CMAKE_CURRENT_BINARY_DIR}/preset_files.cc
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_presets.cmake
  DEPENDS ${SIM_PRESET_DEPENDS}
  COMMENT "Embedding the simulator presets"
  VERBATIM)

skywatch_library(sim
  SOURCES scenario.cc presets.cc ${CMAKE_CURRENT_BINARY_DIR}/preset_files.cc
          world.cc splat.cc renderer.cc simulator.cc sim_output.cc
  DEPS skywatch::camera skywatch::io skywatch::core ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
skywatch_test(sim_test
  SOURCES scenario_test.cc splat_test.cc simulator_test.cc distractors_test.cc
  DEPS skywatch::sim)
skywatch_benchmark(sim_render_benchmark
  SOURCES render_benchmark.cc
  DEPS skywatch::sim)
