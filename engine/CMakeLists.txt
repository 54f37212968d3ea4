# Engine modules, in dependency order. Each folder is one library; a module
# may only link the ones listed before it.
#   core        - ids, time and the host clocks, errors, CSV reading, atomic file output
#   events      - typed events out of the engine and their bus (header only)
#   camera      - camera models (pixel <-> bearing), camera poses, the rig
#   io          - the spec's file formats (rig.json, observation/track CSVs)
#   geo         - the site frame and WGS84 (GeographicLib)
#   c2          - C2 encoders: Cursor on Target, SAPIENT, ASTERIX CAT062 (pure functions of tracks)
#   geometry    - bearings, triangulation, epipolar errors, RANSAC, assignment
#   localization- cross-camera association and 3D localisation
#   tracking    - multi-target 3D tracking
#   alerts      - protected zones and alert rules on live tracks
#   sim         - scenario simulator (rendering and observation modes)
#   detection   - background model and candidate extraction
#   classification - per-camera tracklet features and target classes (drone, bird, aircraft)
#   capture     - frames and frame sources: files, Aravis cameras, callbacks, triggers
#   calibration - intrinsics, lamp spots (from any frame source), extrinsic self-calibration
#   pipeline    - real-time machinery (synchroniser, queues, stages, statistics) and the
#                 surveillance pipeline on it
#   display     - camera images and candidates for the console (JPEG, throttled)
#   evidence    - frame ring buffers, snapshots and clips of alerts (events::Evidence)
#   guidance    - recovery (landing) guidance and MAVLink
#   planning    - coverage and accuracy of a layout, where to add a camera
foreach(module core events camera io geo c2 geometry localization tracking alerts sim detection classification capture calibration pipeline display evidence guidance planning)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
