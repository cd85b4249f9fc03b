# Server tests: a real `rotordem serve` on an ephemeral loopback port (--listen 127.0.0.1:0),
# real clients (Python's http.client, curl, h5py), each test a process bounded by TIMEOUT that
# kills its servers in a finally. Needs curl; h5py (python3-h5py) and jsonschema
# (python3-jsonschema) parts are skipped, with the reason, when the module is missing.
if(NOT TARGET rotordem_server)
  return()
endif()

# Debian's interpreter by default: python3-h5py and python3-jsonschema install there, where a
# pyenv/venv python3 first on PATH cannot see them.
if(EXISTS /usr/bin/python3)
  set(_rotordem_server_python /usr/bin/python3)
else()
  find_program(_rotordem_server_python python3 REQUIRED)
endif()
set(ROTORDEM_SERVER_TEST_PYTHON "${_rotordem_server_python}" CACHE FILEPATH
  "Python 3 for the server tests (with h5py and jsonschema for the full suite)")

# name, timeout [s]; the timing-sensitive ones run alone (RUN_SERIAL) on the 2-core machines.
set(_rotordem_server_tests
  lifecycle 120 0
  errors 120 0
  openapi 120 0
  series 120 0
  live 180 1
  cli 120 0
  analysis_cli 120 0
  http_limits 120 1
  queue 180 1
  concurrency 240 1
  restart 240 1
  drain 240 1
  faults 360 1
  auth 180 0
  study_kinds 180 0
)
while(_rotordem_server_tests)
  list(POP_FRONT _rotordem_server_tests name timeout serial)
  add_test(NAME server_${name}
    COMMAND ${ROTORDEM_SERVER_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(server_${name} PROPERTIES
    ENVIRONMENT "ROTORDEM_BIN=$<TARGET_FILE:rotordem>;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT ${timeout} RUN_SERIAL ${serial} LABELS server)
endwhile()

# Scale-out through Redis Streams: a real redis-server (scripts/install_deps.sh installs it; the
# test exits 77, skipped with the reason, where there is none), an API node and three workers.
add_test(NAME server_broker
  COMMAND ${ROTORDEM_SERVER_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_broker.py)
set_tests_properties(server_broker PROPERTIES
  ENVIRONMENT "ROTORDEM_BIN=$<TARGET_FILE:rotordem>;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 360 RUN_SERIAL 1 SKIP_RETURN_CODE 77 LABELS server)

add_test(NAME server_readme_examples
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_examples_test.sh $<TARGET_FILE:rotordem>
          ${PROJECT_SOURCE_DIR} ${ROTORDEM_SERVER_TEST_PYTHON})
set_tests_properties(server_readme_examples PROPERTIES TIMEOUT 240 LABELS server)

# Headless Chromium against a live server, the page on another loopback origin (CORS, tokens).
# Exits 77 (skipped, the reason printed) when chromium is missing or cannot start.
add_test(NAME server_browser_cors
  COMMAND ${ROTORDEM_SERVER_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_browser_cors.py)
set_tests_properties(server_browser_cors PROPERTIES
  ENVIRONMENT "ROTORDEM_BIN=$<TARGET_FILE:rotordem>;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 240 SKIP_RETURN_CODE 77 LABELS "server;browser")

# The CLI's output on a terminal (a pseudo-terminal from util-linux's `script`) and elsewhere.
add_test(NAME cli_tty COMMAND ${ROTORDEM_SERVER_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_tty.py)
set_tests_properties(cli_tty PROPERTIES
  ENVIRONMENT "ROTORDEM_BIN=$<TARGET_FILE:rotordem>;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 180 LABELS unit)

# The Python client (clients/python) against a live server, and its offline pip install.
set(_rotordem_client_dir ${PROJECT_SOURCE_DIR}/clients/python)
add_test(NAME client_python
  COMMAND ${ROTORDEM_SERVER_TEST_PYTHON} ${_rotordem_client_dir}/tests/test_client.py)
set_tests_properties(client_python PROPERTIES
  ENVIRONMENT "ROTORDEM_BIN=$<TARGET_FILE:rotordem>;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 240 LABELS server)
add_test(NAME client_python_install
  COMMAND ${ROTORDEM_SERVER_TEST_PYTHON} ${_rotordem_client_dir}/tests/test_install.py)
set_tests_properties(client_python_install PROPERTIES
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1" TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS unit)
# Its type hints hold (mypy --strict; skipped when Debian's mypy is missing).
find_program(ROTORDEM_MYPY mypy)
if(ROTORDEM_MYPY)
  add_test(NAME client_python_types
    COMMAND ${ROTORDEM_MYPY} --strict --ignore-missing-imports --no-incremental
            ${_rotordem_client_dir}/rotordem)
  set_tests_properties(client_python_types PROPERTIES TIMEOUT 300 LABELS unit)
endif()

# C++ unit tests of server pieces that need no socket (the cgroup CPU quota parser, the shard codec).
include(GoogleTest)
add_executable(server_unit_tests cpu_quota_test.cc shard_codec_test.cc)
target_link_libraries(server_unit_tests PRIVATE rotordem_server GTest::gtest_main
  rotordem_warnings)
gtest_discover_tests(server_unit_tests PROPERTIES LABELS unit)
