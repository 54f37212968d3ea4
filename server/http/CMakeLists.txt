# The HTTP/WebSocket core (docs/server.md): the REST routes, tokens, the hub
# that turns engine events into stream messages, the Beast sessions and the
# console's static files. It hears the engine only through engine/events,
# commands the recovery controller through its C++ interface, persists
# through db/, and knows no site and no wizard: other parts mount their routes
# (ApiOptions::routes, server/http/api.h). Zone bodies and files are read with
# engine/io's strict JSON reader.
skywatch_library(http
  SOURCES api.cc auth.cc camera_image_api.cc event_json.cc http_server.cc hub.cc plan_api.cc plan_json.cc
          recovery_api.cc static_files.cc zone_json.cc incident_api.cc query.cc tar_writer.cc
          geojson.cc prometheus.cc
  DEPS skywatch::events skywatch::db skywatch::geo skywatch::planning skywatch::guidance skywatch::alerts skywatch::io Boost::headers
       nlohmann_json::nlohmann_json Threads::Threads)
