# cmake -DSOURCE=clients/dashboard -DWORK=<build>/dashboard -DNPM=<npm or empty> -DOUTPUT=...
#       -P build_dashboard.cmake
# The dashboard's assets into the binary: `npm ci` of clients/dashboard/package-lock.json in the
# build tree (never in the source tree), then src/{index.html,app.js,app.css} and uPlot's
# prebuilt IIFE bundle and style sheet embedded as dashboard_files() (server/http/embedded.h).
# Without npm, or when `npm ci` fails (no registry), the build still succeeds: the binary has
# no dashboard and GET / answers a page with the reason.
include(${CMAKE_CURRENT_LIST_DIR}/embed_files.cmake)
set(_reason "")
set(_uplot_js "${WORK}/node_modules/uplot/dist/uPlot.iife.min.js")
set(_uplot_css "${WORK}/node_modules/uplot/dist/uPlot.min.css")
if(NOT NPM)
  set(_reason "the dashboard assets were not built: npm was not found when rotordem was configured. Install nodejs and npm (scripts/install_deps.sh does), reconfigure (cmake -S . -B BUILD) and build again.")
else()
  file(MAKE_DIRECTORY "${WORK}")
  file(COPY_FILE "${SOURCE}/package.json" "${WORK}/package.json" ONLY_IF_DIFFERENT)
  file(COPY_FILE "${SOURCE}/package-lock.json" "${WORK}/package-lock.json" ONLY_IF_DIFFERENT)
  # npm ci again only when the lock file changed since the last install.
  set(_stamp "${WORK}/node_modules/.rotordem-lock")
  file(SHA256 "${SOURCE}/package-lock.json" _lock_hash)
  set(_installed "")
  if(EXISTS "${_stamp}")
    file(READ "${_stamp}" _installed)
  endif()
  if(NOT _installed STREQUAL _lock_hash OR NOT EXISTS "${_uplot_js}")
    message(STATUS "dashboard: npm ci (clients/dashboard/package-lock.json)")
    execute_process(
      COMMAND "${NPM}" ci --no-audit --no-fund --ignore-scripts --loglevel=error
      WORKING_DIRECTORY "${WORK}"
      RESULT_VARIABLE _rc
      OUTPUT_VARIABLE _out
      ERROR_VARIABLE _err
      TIMEOUT 300)
    if(_rc EQUAL 0 AND EXISTS "${_uplot_js}")
      file(WRITE "${_stamp}" "${_lock_hash}")
    else()
      string(STRIP "${_err}" _err)
      string(REGEX REPLACE "\n.*" "" _err "${_err}")
      message(WARNING "dashboard: npm ci failed (${_rc}): ${_err}; the binary has no dashboard")
      set(_reason "the dashboard assets were not built: npm ci failed when rotordem was built (${_rc}: ${_err}). Check that the npm registry can be reached, then touch clients/dashboard/package-lock.json and build again.")
    endif()
  endif()
endif()

set(_files "")
if(_reason STREQUAL "")
  file(MAKE_DIRECTORY "${WORK}/assets")
  file(COPY_FILE "${_uplot_js}" "${WORK}/assets/uplot.js" ONLY_IF_DIFFERENT)
  file(COPY_FILE "${_uplot_css}" "${WORK}/assets/uplot.css" ONLY_IF_DIFFERENT)
  set(_files "${SOURCE}/src/index.html" "${SOURCE}/src/app.js" "${SOURCE}/src/app.css"
             "${WORK}/assets/uplot.js" "${WORK}/assets/uplot.css")
endif()
rotordem_embed_files("${OUTPUT}" dashboard_files "${_reason}" ${_files})
