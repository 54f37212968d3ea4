# The web console's tests, run by ctest like every other test (docs/console.md
# "Tests in CI"): its Vitest unit tests, a type-checked production build into
# the build tree, and the browser end-to-end test against a real
# `skywatch serve` in Debian's Chromium (playwright-core).
#
# They need Node.js, web/node_modules and /usr/bin/chromium:
# deploy/install-web-deps.sh installs them, and deploy/test.sh (CI) runs it
# and configures with -DSKYWATCH_WEB_TESTS=ON, so a missing piece fails CI
# instead of skipping. A developer build without npm leaves them out.
find_program(SKYWATCH_NPM npm)
find_program(SKYWATCH_NODE node)
set(web_tests_default OFF)
if(SKYWATCH_NPM AND SKYWATCH_NODE AND EXISTS ${SKYWATCH_SOURCE_ROOT}/web/node_modules)
  set(web_tests_default ON)
endif()
option(SKYWATCH_WEB_TESTS "Run the web console's unit and browser tests with ctest"
       ${web_tests_default})
if(NOT SKYWATCH_WEB_TESTS OR NOT SKYWATCH_BUILD_TESTS)
  return()
endif()
if(NOT SKYWATCH_NPM OR NOT SKYWATCH_NODE)
  message(FATAL_ERROR "SKYWATCH_WEB_TESTS=ON needs node and npm (deploy/install-web-deps.sh)")
endif()

set(web_dir ${SKYWATCH_SOURCE_ROOT}/web)
set(web_dist ${CMAKE_BINARY_DIR}/web-dist)

add_test(NAME console_unit_tests COMMAND ${SKYWATCH_NPM} test --silent
         WORKING_DIRECTORY ${web_dir})
set_tests_properties(console_unit_tests PROPERTIES TIMEOUT 300)

# Type check + Vite build into the build tree (the source tree's web/dist is
# the developer's), shared by the e2e test through a fixture.
add_test(NAME console_typecheck COMMAND ${SKYWATCH_NPM} exec --no -- tsc --noEmit
         WORKING_DIRECTORY ${web_dir})
add_test(NAME console_bundle
         COMMAND ${SKYWATCH_NPM} exec --no -- vite build --outDir ${web_dist} --emptyOutDir
                 --logLevel warn
         WORKING_DIRECTORY ${web_dir})
set_tests_properties(console_typecheck PROPERTIES TIMEOUT 300)
set_tests_properties(console_bundle PROPERTIES TIMEOUT 300 FIXTURES_SETUP console_dist)

# A browser test: node SCRIPT against the built skywatch and console, its
# screenshots under test-artifacts/ARTIFACTS; serial, so its time bounds
# (e.g. "tracks shown within 15 s") are not measured against a machine busy
# with the other tests.
function(skywatch_e2e_test name artifacts timeout)
  add_test(NAME ${name}
           COMMAND ${SKYWATCH_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.mjs
                   --skywatch $<TARGET_FILE:skywatch> --web ${web_dist}
                   --artifacts ${CMAKE_BINARY_DIR}/test-artifacts/${artifacts}
           WORKING_DIRECTORY ${SKYWATCH_SOURCE_ROOT})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${timeout} RUN_SERIAL TRUE
                       FIXTURES_REQUIRED console_dist)
endfunction()

# The console: login, tracks, camera images, alerts, playback.
skywatch_e2e_test(console_e2e "" 300)
# The recovery panel in the browser on the demo site's cooperative drone:
# arm, start, approach, abort -> hover (docs/console.md "Recovery").
skywatch_e2e_test(recovery_e2e recovery 300)
# The calibration wizard walked in the browser on the demo site's simulated
# flight (rendered and searched for spots by the server: ~10 s of CPU).
skywatch_e2e_test(wizard_e2e wizard 400)
# The planner: a proposed layout dragged beside the active one, its coverage
# recomputed, the suggested camera accepted, the active rig unchanged.
skywatch_e2e_test(planner_e2e planner 120)
# The incidents view on the demo's first incident: the snapshot per camera
# that saw the track, every clip played in Chromium, notes over a reload,
# the export's tar listing, ack, viewer read-only, admin delete.
skywatch_e2e_test(incidents_e2e incidents 300)
