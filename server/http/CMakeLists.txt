# rotordem_server: `rotordem serve`, the HTTP/JSON service (Boost.Beast, header-only) with a
# SQLite job store, a bounded job queue and a worker pool running core::run_sweep.
find_package(Boost 1.81 REQUIRED)
find_package(SQLite3 REQUIRED)

# api/openapi.json is compiled into the binary (GET /v1/openapi.json needs no file at run time).
set(_rotordem_openapi_json ${PROJECT_SOURCE_DIR}/api/openapi.json)
set(_rotordem_openapi_cc ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cc)
add_custom_command(
  OUTPUT ${_rotordem_openapi_cc}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${_rotordem_openapi_json} -DOUTPUT=${_rotordem_openapi_cc}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_openapi.cmake
  DEPENDS ${_rotordem_openapi_json} ${CMAKE_CURRENT_SOURCE_DIR}/embed_openapi.cmake
  COMMENT "Embedding api/openapi.json"
  VERBATIM)

# The bundled examples (GET /v1/examples) and the dashboard (GET /) are compiled in too.
file(GLOB _rotordem_examples CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/api/examples/*.json)
set(_rotordem_examples_cc ${CMAKE_CURRENT_BINARY_DIR}/example_files.cc)
add_custom_command(
  OUTPUT ${_rotordem_examples_cc}
  COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/api/examples
          -DOUTPUT=${_rotordem_examples_cc} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_examples.cmake
  DEPENDS ${_rotordem_examples} ${CMAKE_CURRENT_SOURCE_DIR}/embed_examples.cmake
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  COMMENT "Embedding api/examples"
  VERBATIM)

# The dashboard: clients/dashboard (npm ci of its package-lock.json in the build tree, uPlot),
# embedded; without npm the build succeeds and GET / says why there is no dashboard.
find_program(ROTORDEM_NPM npm)
if(NOT ROTORDEM_NPM)
  message(STATUS "npm not found: rotordem is built without its dashboard (GET / says so)")
endif()
set(_rotordem_dashboard_dir ${PROJECT_SOURCE_DIR}/clients/dashboard)
set(_rotordem_dashboard_cc ${CMAKE_CURRENT_BINARY_DIR}/dashboard_files.cc)
add_custom_command(
  OUTPUT ${_rotordem_dashboard_cc}
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${_rotordem_dashboard_dir}
          -DWORK=${PROJECT_BINARY_DIR}/dashboard -DNPM=${ROTORDEM_NPM}
          -DOUTPUT=${_rotordem_dashboard_cc} -P ${CMAKE_CURRENT_SOURCE_DIR}/build_dashboard.cmake
  DEPENDS ${_rotordem_dashboard_dir}/package-lock.json ${_rotordem_dashboard_dir}/src/index.html
          ${_rotordem_dashboard_dir}/src/app.js ${_rotordem_dashboard_dir}/src/app.css
          ${CMAKE_CURRENT_SOURCE_DIR}/build_dashboard.cmake
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  COMMENT "Building the dashboard's assets (clients/dashboard)"
  VERBATIM)

find_package(ZLIB REQUIRED)
# hiredis: Redis's C client, for the Streams broker (serve --broker, rotordem worker).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)

add_library(rotordem_server STATIC
  auth.cc
  broker.cc
  broker_worker.cc
  config.cc
  cpu_quota.cc
  cors.cc
  healthcheck.cc
  http_client.cc
  job_queue.cc
  job_service.cc
  job_store.cc
  log.cc
  metrics.cc
  problem.cc
  redis_client.cc
  result_files.cc
  router.cc
  serve.cc
  session.cc
  sha256.cc
  shard_codec.cc
  worker_pool.cc
  gzip.cc
  router_live.cc
  ${_rotordem_openapi_cc}
  ${_rotordem_examples_cc}
  ${_rotordem_dashboard_cc}
)
target_include_directories(rotordem_server PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(rotordem_server SYSTEM PRIVATE ${Boost_INCLUDE_DIRS}
  ${SQLite3_INCLUDE_DIRS})
# Asio without its deprecated interfaces. (beast::string_view is std::string_view in C++17 and
# later without BOOST_BEAST_USE_STD_STRING_VIEW, which Boost 1.81 deprecates with a message.)
target_compile_definitions(rotordem_server PRIVATE BOOST_ASIO_NO_DEPRECATED)
# The tsan preset: Boost's spinlocks use std::atomic_thread_fence, which GCC's -Wtsan flags
# (and -Werror would make fatal) although it is Boost's, not ours.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
  target_compile_options(rotordem_server PRIVATE -Wno-tsan)
endif()
target_link_libraries(rotordem_server
  PUBLIC rotordem_api rotordem_core
  PRIVATE Boost::headers SQLite::SQLite3 ZLIB::ZLIB PkgConfig::HIREDIS Threads::Threads rotordem_warnings)
