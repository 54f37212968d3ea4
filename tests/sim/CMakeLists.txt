# `skywatch simulate` end to end: outputs readable by the other commands'
# readers, determinism, presets, bad scenarios.
skywatch_test(sim_cli_test
  SOURCES sim_cli_test.cc
  DEPS skywatch_testing skywatch::sim skywatch::io ${OpenCV_LIBS})
add_dependencies(sim_cli_test skywatch)

# Every preset's outputs (observation mode, a short rendered run, the printed
# text) hash to the recorded tests/sim/preset_outputs.sha256 (issue 23).
add_test(NAME sim_preset_outputs
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/preset_outputs.sh $<TARGET_FILE:skywatch> --check
          ${CMAKE_CURRENT_SOURCE_DIR}/preset_outputs.sha256)
set_tests_properties(sim_preset_outputs PROPERTIES TIMEOUT 600 LABELS output_hashes)
