# Container tests (label `container`): the Dockerfile built and run with Debian's podman, and
# deploy/compose.yaml run with podman-compose (deploy/README.md, "Containers built and run for
# real"). They are opt-in (ROTORDEM_CONTAINER_TESTS=1): cold they cost many minutes of a 2-core
# machine (the Debian base images by debootstrap, the build stage's packages, the server
# compiled). Without it, or where podman cannot run, each exits 77 (skipped) and prints why.
# container_build is the fixture of the others; all three run alone (RUN_SERIAL): the build
# loads both cores for minutes. Debian's interpreter, as tests/server.
if(EXISTS /usr/bin/python3)
  set(_rotordem_container_python /usr/bin/python3)
else()
  find_program(_rotordem_container_python python3 REQUIRED)
endif()

add_test(NAME container_build
  COMMAND ${_rotordem_container_python} ${CMAKE_CURRENT_SOURCE_DIR}/test_build.py)
set_tests_properties(container_build PROPERTIES
  FIXTURES_SETUP rotordem_image TIMEOUT 4800 RUN_SERIAL 1 SKIP_RETURN_CODE 77
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1" LABELS container)

foreach(name image compose)
  add_test(NAME container_${name}
    COMMAND ${_rotordem_container_python} ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(container_${name} PROPERTIES
    FIXTURES_REQUIRED rotordem_image TIMEOUT 600 RUN_SERIAL 1 SKIP_RETURN_CODE 77
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1" LABELS container)
endforeach()
