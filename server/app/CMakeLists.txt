# The application: a site assembled from an engine, a store and a server
# (`skywatch serve`): the site config, the demo and configured sites' engines
# and calibration flights, the layout a site runs on.
skywatch_library(app
  SOURCES c2_config.cc c2_link.cc c2_outputs.cc evidence_config.cc history_config.cc demo_calibration.cc demo_engine.cc demo_recovery.cc detector_config.cc
          edge_node.cc frame_engine.cc health_publisher.cc mqtt_site_engine.cc result_publisher.cc serve.cc
          site_calibration.cc site_config.cc site_engine.cc site_layout.cc
  DEPS skywatch::events skywatch::scaleout skywatch::wizard skywatch::http skywatch::surveillance skywatch::display
       skywatch::evidence skywatch::guidance skywatch::alerts skywatch::sim skywatch::pipeline skywatch::capture skywatch::io
       skywatch::c2 skywatch::db Boost::headers)
