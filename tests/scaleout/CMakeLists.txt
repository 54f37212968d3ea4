# The scale-out end to end: a loopback mosquitto, `skywatch edge` processes
# and the fusion node's engine (docs/scale-out.md). Needs /usr/sbin/mosquitto.
# Five processes on a live clock: run alone (RUN_SERIAL), as the browser
# tests are, so that the other tests' load does not cost them frame sets.
skywatch_test(scaleout_site_test
  SOURCES scaleout_site_test.cc
  DEPS skywatch::app skywatch::scaleout skywatch_metrics skywatch::surveillance skywatch::sim
  PROPERTIES RUN_SERIAL TRUE)
if(TARGET scaleout_site_test)
  add_dependencies(scaleout_site_test skywatch)
endif()
