include(GoogleTest)

# The implicit integrator (rotordem_stiff, SUNDIALS CVODE) through the core's run loop.
add_executable(stiff_tests stiff_test.cc)
target_link_libraries(stiff_tests PRIVATE rotordem_stiff rotordem_api rotordem_core
  rotordem_test_scenes GTest::gtest_main rotordem_warnings)
target_compile_definitions(stiff_tests PRIVATE
  ROTORDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(stiff_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS unit)

# The rub-impact Jeffcott rotor with gravity of issue 14: automatic against RK4 at 800 and
# 1600 steps per period (probe speeds 0.70-1.30 omega_n).
add_executable(rub_gravity_tests rub_gravity_test.cc)
target_link_libraries(rub_gravity_tests PRIVATE rotordem_stiff rotordem_core rotordem_test_scenes GTest::gtest_main rotordem_warnings)
gtest_discover_tests(rub_gravity_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS validation)

# The period test of dopri5 and bdf follows their measured map error (the rub Jeffcott with
# gravity and tangential springs: period-1 at 1.20 omega_n, chaotic at 0.90).
add_executable(adaptive_period_tests adaptive_period_test.cc)
target_link_libraries(adaptive_period_tests PRIVATE rotordem_stiff rotordem_core rotordem_test_scenes GTest::gtest_main rotordem_warnings)
gtest_discover_tests(adaptive_period_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS validation)

# The Lyapunov exponent of bdf from the variational equations (CVODES forward sensitivity):
# a linear Jeffcott against its closed form, the rub Jeffcott with gravity against RK4 1600.
add_executable(lyapunov_variational_tests lyapunov_variational_test.cc)
target_link_libraries(lyapunov_variational_tests PRIVATE rotordem_stiff rotordem_core rotordem_test_scenes GTest::gtest_main rotordem_warnings)
gtest_discover_tests(lyapunov_variational_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS validation)
