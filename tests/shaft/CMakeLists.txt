# shaft_tests: the continuous-shaft bending operator, the span reduction and the linear modes
# against closed forms (physics.md §4.6, §4.7) and an independent FE model.
add_executable(shaft_tests
  shaft_beam_test.cc
  shaft_fe_test.cc
  shaft_modes_test.cc
  shaft_statics_test.cc
)
target_link_libraries(shaft_tests PRIVATE GTest::gtest_main rotordem_core rotordem_warnings)
include(GoogleTest)
gtest_discover_tests(shaft_tests)
