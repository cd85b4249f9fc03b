# The `rotordem` executable: CLI (simulate, sweep, modes, validate) and `rotordem serve`.
# server/http/ (the Beast service) has its own CMakeLists.txt defining rotordem_server.
if(ROTORDEM_BUILD_SERVER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/http/CMakeLists.txt)
  add_subdirectory(http)
endif()

add_executable(rotordem
  cli_args.cc
  cli_campbell.cc
  cli_continue.cc
  cli_modes.cc
  cli_runup.cc
  cli_simulate.cc
  cli_sweep.cc
  main.cc
)
target_link_libraries(rotordem PRIVATE rotordem_api rotordem_core rotordem_stiff rotordem_warnings)
if(TARGET rotordem_server)
  target_link_libraries(rotordem PRIVATE rotordem_server)
  target_compile_definitions(rotordem PRIVATE ROTORDEM_WITH_SERVER=1)
endif()
