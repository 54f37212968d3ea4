skywatch_library(sim
  SOURCES strict_json.cc scenario.cc presets.cc world.cc splat.cc renderer.cc simulator.cc
          sim_output.cc
  DEPS skywatch::camera skywatch::io skywatch::core ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
skywatch_test(sim_test
  SOURCES scenario_test.cc splat_test.cc simulator_test.cc
  DEPS skywatch::sim)
skywatch_benchmark(sim_render_benchmark
  SOURCES render_benchmark.cc
  DEPS skywatch::sim)
