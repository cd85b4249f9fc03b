include(GoogleTest)

# The implicit integrator (rotordem_stiff, SUNDIALS CVODE) through the core's run loop.
add_executable(stiff_tests stiff_test.cc)
target_link_libraries(stiff_tests PRIVATE rotordem_stiff rotordem_api rotordem_core
  rotordem_test_scenes GTest::gtest_main rotordem_warnings)
target_compile_definitions(stiff_tests PRIVATE
  ROTORDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(stiff_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS unit)
