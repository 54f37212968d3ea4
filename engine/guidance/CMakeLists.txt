skywatch_library(guidance
  SOURCES guidance.cc mavlink.cc mavlink_udp.cc uav_sim.cc recovery_sim.cc sim_vehicle.cc
          recovery_controller.cc
  DEPS skywatch::events skywatch::tracking skywatch::localization skywatch::camera skywatch::core Eigen3::Eigen)
skywatch_test(guidance_test
  SOURCES guidance_test.cc mavlink_test.cc recovery_sim_test.cc recovery_controller_test.cc
  DEPS skywatch::guidance)
