# cmake -DSOURCE=tests/browser -DWORK=<build>/tests/browser -DNPM=<npm> -P npm_ci.cmake
# The browser test's npm packages (puppeteer-core, pinned by package-lock.json) into the build
# tree. Never fails: without npm or a registry the browser test skips and prints why.
if(NOT NPM)
  message("browser: npm not found; the browser test will skip")
  return()
endif()
file(MAKE_DIRECTORY "${WORK}")
file(COPY_FILE "${SOURCE}/package.json" "${WORK}/package.json" ONLY_IF_DIFFERENT)
file(COPY_FILE "${SOURCE}/package-lock.json" "${WORK}/package-lock.json" ONLY_IF_DIFFERENT)
file(SHA256 "${SOURCE}/package-lock.json" _hash)
set(_stamp "${WORK}/node_modules/.rotordem-lock")
if(EXISTS "${_stamp}")
  file(READ "${_stamp}" _installed)
  if(_installed STREQUAL _hash)
    message("browser: node_modules up to date")
    return()
  endif()
endif()
# PUPPETEER_SKIP_DOWNLOAD: puppeteer-core downloads no browser anyway; the test uses Debian's.
set(ENV{PUPPETEER_SKIP_DOWNLOAD} 1)
execute_process(COMMAND "${NPM}" ci --no-audit --no-fund --ignore-scripts --loglevel=error
                WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE _rc TIMEOUT 400)
if(_rc EQUAL 0)
  file(WRITE "${_stamp}" "${_hash}")
else()
  message("browser: npm ci failed (${_rc}); the browser test will skip")
endif()
