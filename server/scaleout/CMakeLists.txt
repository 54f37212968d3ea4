# The scale-out's transport (docs/scale-out.md): the versioned candidate and
# status messages, the libmosquitto client, the broker settings and the
# fusion node's inbox that turns the nodes' messages into the surveillance
# pipeline's cameras. MQTT only carries; the engine knows nothing of it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
skywatch_library(scaleout
  SOURCES broker_config.cc candidate_inbox.cc candidate_message.cc candidate_recording.cc
          mosquitto_client.cc
  DEPS skywatch::events skywatch::surveillance skywatch::capture skywatch::io PkgConfig::MOSQUITTO)

skywatch_test(scaleout_test
  SOURCES candidate_message_test.cc candidate_inbox_test.cc
  DEPS skywatch::scaleout)
