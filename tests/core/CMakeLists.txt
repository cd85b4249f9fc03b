include(GoogleTest)

add_library(rotordem_test_scenes INTERFACE)
target_include_directories(rotordem_test_scenes INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(core_tests
  contact_test.cc
  film_long_test.cc
  jeffcott_test.cc
  oil_film_test.cc
  rub_jeffcott_test.cc
  stress_test.cc
  torsion_test.cc
)
target_link_libraries(core_tests PRIVATE rotordem_core rotordem_test_scenes GTest::gtest_main
  rotordem_warnings)
# Labels (ctest -L unit runs the fast set): the Stress.* suite is `stress`, the rest `unit`. One
# label per discovery: gtest_discover_tests (CMake 3.25) flattens list-valued properties.
gtest_discover_tests(core_tests TEST_FILTER "-Stress.*" DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300 LABELS unit)
gtest_discover_tests(core_tests TEST_FILTER "Stress.*" DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300 LABELS stress)

# Its own binary: it replaces the global operator new to count allocations.
add_executable(core_allocation_tests allocation_test.cc)
target_compile_options(core_allocation_tests PRIVATE -Wno-mismatched-new-delete)
target_link_libraries(core_allocation_tests PRIVATE rotordem_core rotordem_test_scenes
  GTest::gtest_main rotordem_warnings)
gtest_discover_tests(core_allocation_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS unit)

# The continuation engine against closed forms (rub Jeffcott full-rub branch, Duffing folds).
add_executable(continuation_tests continuation_test.cc)
target_link_libraries(continuation_tests PRIVATE rotordem_core GTest::gtest_main rotordem_warnings)
gtest_discover_tests(continuation_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation
  TIMEOUT 120)

# Run-up / coast-down order tracking on the linear Jeffcott (independent integration, FRF, passage).
add_executable(runup_tests runup_test.cc)
target_link_libraries(runup_tests PRIVATE rotordem_core rotordem_test_scenes GTest::gtest_main
  rotordem_warnings)
gtest_discover_tests(runup_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation TIMEOUT 120)

# The fixed-step automatic's tolerance bounds the attractor's error (issue 14): a tolerance
# ladder against a dopri5 reference, the round-off warning, the default's stable step.
add_executable(automatic_tolerance_tests automatic_tolerance_test.cc)
target_link_libraries(automatic_tolerance_tests PRIVATE rotordem_core rotordem_test_scenes
  GTest::gtest_main rotordem_warnings)
gtest_discover_tests(automatic_tolerance_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation
  TIMEOUT 120)
