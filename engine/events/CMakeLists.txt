# The typed events that leave the engine and the bus that carries them
# (docs/server.md "Events"): header only, plain values on engine/core.
add_library(skywatch_events INTERFACE)
add_library(skywatch::events ALIAS skywatch_events)
target_include_directories(skywatch_events INTERFACE ${SKYWATCH_SOURCE_ROOT})
target_link_libraries(skywatch_events INTERFACE skywatch::core)
