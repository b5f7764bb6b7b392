# The HTML pages in a real browser: headless Chromium driven by Selenium (Debian chromium,
# chromium-driver, python3-selenium) against a real `sphdrop serve`. Screenshots land in
# <build>/artifacts/browser/ (CI: build-ci/artifacts/browser/). Label: browser.
find_program(SPHDROP_CHROMIUM chromium PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SPHDROP_CHROMEDRIVER chromedriver PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SPHDROP_SYSTEM_PYTHON OR NOT SPHDROP_CHROMIUM OR NOT SPHDROP_CHROMEDRIVER OR NOT TARGET sphdrop)
  message(STATUS "browser test: skipped (needs /usr/bin/python3, chromium and chromedriver)")
  return()
endif()
execute_process(COMMAND ${SPHDROP_SYSTEM_PYTHON} -c "import selenium, requests, pytest"
  RESULT_VARIABLE missing_modules OUTPUT_QUIET ERROR_QUIET)
if(missing_modules)
  message(STATUS "browser test: skipped (python3-selenium, -requests or -pytest missing)")
  return()
endif()
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)  # pytest --basetemp needs its parent
add_test(NAME browser_pages
  COMMAND ${SPHDROP_SYSTEM_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
          --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp/pytest)
set_tests_properties(browser_pages PROPERTIES LABELS "browser" TIMEOUT 300
  ENVIRONMENT "SPHDROP_BIN=$<TARGET_FILE:sphdrop>;SPHDROP_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts/browser;SPHDROP_CHROMIUM=${SPHDROP_CHROMIUM};SPHDROP_CHROMEDRIVER=${SPHDROP_CHROMEDRIVER}")
