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

add_library(rotordem_server STATIC
  auth.cc
  config.cc
  cors.cc
  healthcheck.cc
  job_queue.cc
  job_service.cc
  job_store.cc
  log.cc
  metrics.cc
  problem.cc
  result_files.cc
  router.cc
  serve.cc
  session.cc
  sha256.cc
  worker_pool.cc
  ${_rotordem_openapi_cc}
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
  PRIVATE Boost::headers SQLite::SQLite3 Threads::Threads rotordem_warnings)
