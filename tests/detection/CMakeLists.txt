# Detection on real footage and the `skywatch detect` command line.
skywatch_test(detection_footage_test
  SOURCES real_footage_test.cc detect_cli_test.cc detect_class_test.cc
  DEPS skywatch_testing skywatch::detection skywatch::classification skywatch::io)
add_dependencies(detection_footage_test skywatch)

# The rendered swarm preset (small, faint UAVs), scored per camera against the
# simulator's per-camera truth; in process (no video encode/decode).
skywatch_test(detection_swarm_test
  SOURCES swarm_detection_test.cc
  DEPS skywatch::detection skywatch::sim)
