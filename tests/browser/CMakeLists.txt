# The dashboard in headless Chromium (label `browser`): a fixture installs puppeteer-core
# (package-lock.json) into the build tree, then dashboard_test.py runs a live server with a
# finished and a running job and drives the page. Skipped, with the reason printed, when
# chromium, node or the npm packages are missing, or the binary has no dashboard.
if(NOT TARGET rotordem)
  return()
endif()
find_program(ROTORDEM_TEST_NPM npm)
add_test(NAME browser_npm_ci
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}
          -DNPM=${ROTORDEM_TEST_NPM} -P ${CMAKE_CURRENT_SOURCE_DIR}/npm_ci.cmake)
set_tests_properties(browser_npm_ci PROPERTIES FIXTURES_SETUP browser_npm TIMEOUT 450
  LABELS browser)
add_test(NAME browser_dashboard
  COMMAND ${ROTORDEM_SERVER_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.py
          ${CMAKE_CURRENT_BINARY_DIR}/node_modules ${CMAKE_CURRENT_BINARY_DIR}/dashboard.png)
set_tests_properties(browser_dashboard PROPERTIES FIXTURES_REQUIRED browser_npm
  ENVIRONMENT "ROTORDEM_BIN=$<TARGET_FILE:rotordem>;PYTHONDONTWRITEBYTECODE=1"
  SKIP_RETURN_CODE 77 TIMEOUT 420 RUN_SERIAL 1 LABELS browser)
