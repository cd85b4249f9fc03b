# libFuzzer targets, built only with -DROTORDEM_FUZZ=ON under clang (see tests/fuzz/run.sh):
#   fuzz_job_json  the job and scene JSON loaders (+ the cost estimate of an accepted job)
#   fuzz_http      raw bytes -> Beast's request parser (the session's limits) -> Router::handle
# Seed corpora: corpus/job_json and corpus/http (kept in the repository; run.sh also seeds
# fuzz_job_json from api/examples and api/examples/invalid).
add_executable(fuzz_job_json fuzz_job_json.cc)
target_link_libraries(fuzz_job_json PRIVATE rotordem_api rotordem_core)
target_link_options(fuzz_job_json PRIVATE -fsanitize=fuzzer)

if(TARGET rotordem_server)
  find_package(Boost 1.81 REQUIRED)
  add_executable(fuzz_http fuzz_http.cc)
  target_include_directories(fuzz_http SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
  target_compile_definitions(fuzz_http PRIVATE BOOST_ASIO_NO_DEPRECATED)
  target_link_libraries(fuzz_http PRIVATE rotordem_server Boost::headers Threads::Threads)
  target_link_options(fuzz_http PRIVATE -fsanitize=fuzzer)
endif()
