# The scale-out end to end: a loopback mosquitto, `skywatch edge` processes
# and the fusion node's engine (docs/scale-out.md). Needs /usr/sbin/mosquitto.
# Five processes on a live clock: run alone (RUN_SERIAL), as the browser
# tests are, so that the other tests' load does not cost them frame sets.
# Edge nodes played in-process (a simulated site's candidate messages,
# published on the wall clock): the benchmark's and the replay test's.
if(SKYWATCH_BUILD_TESTS OR SKYWATCH_BUILD_BENCHMARKS)
  skywatch_library(scaleout_testing
    SOURCES simulated_edges.cc measured_fusion_node.cc two_arrays.cc
    DEPS skywatch::scaleout skywatch::surveillance skywatch::pipeline skywatch::sim)
endif()

skywatch_test(scaleout_site_test
  SOURCES scaleout_site_test.cc
  DEPS skywatch::scaleout_testing skywatch::app skywatch::scaleout skywatch_metrics skywatch::surveillance skywatch::sim
  PROPERTIES RUN_SERIAL TRUE)
if(TARGET scaleout_site_test)
  add_dependencies(scaleout_site_test skywatch)
endif()

# Hand-over over the broker: two `skywatch edge` processes, one array each,
# the fusion node in the test (two_arrays.h); ~17 s on the wall clock.
skywatch_test(scaleout_handover_test
  SOURCES handover_test.cc
  DEPS skywatch::scaleout_testing skywatch::app skywatch::scaleout skywatch::surveillance skywatch::sim
  PROPERTIES RUN_SERIAL TRUE)
if(TARGET scaleout_handover_test)
  add_dependencies(scaleout_handover_test skywatch)
endif()

# The broker link over TLS with client certificates (a loopback mosquitto,
# certificates made by openssl in the test).
skywatch_test(mqtt_tls_test
  SOURCES mqtt_tls_test.cc
  DEPS skywatch::scaleout)
if(TARGET mqtt_tls_test)
  target_compile_definitions(mqtt_tls_test PRIVATE
    SKYWATCH_EXAMPLE_ACL="${SKYWATCH_SOURCE_ROOT}/deploy/systemd/mosquitto-skywatch.acl")
endif()

# The fusion node at 16 cameras / 4 nodes / 30 Hz / 20 UAVs (docs/scale-out.md
# "Sizing"); the last benchmark runs a loopback mosquitto.
skywatch_benchmark(fusion_benchmark
  SOURCES fusion_benchmark.cc
  DEPS skywatch::scaleout_testing GTest::gtest)

# Two arrays in one site frame: a track hands over between them keeping its id.
skywatch_test(scaleout_arrays_test
  SOURCES arrays_test.cc
  DEPS skywatch::scaleout_testing skywatch::surveillance skywatch::sim)
