# shaft_tests: the continuous-shaft bending operator, the span reduction and the linear modes
# against closed forms (docs/physics.md §4.6, §4.7) and an independent FE model; multi-span shafts
# through compiled scenes (core/model/compile.cc) and core/study/modes (README.md in this directory).
add_executable(shaft_tests
  multispan_compile_test.cc
  multispan_modes_test.cc
  multispan_reduction_test.cc
  multispan_speed_test.cc
  multispan_statics_test.cc
  multispan_torsion_test.cc
  shaft_beam_test.cc
  shaft_fe_test.cc
  shaft_modes_test.cc
  shaft_statics_test.cc
)
target_link_libraries(shaft_tests PRIVATE GTest::gtest_main rotordem_core rotordem_warnings)
include(GoogleTest)
gtest_discover_tests(shaft_tests PROPERTIES LABELS unit)

# The Craig-Bampton shaft reduction against the full model (turbine_generator.json, a uniform
# torsional shaft): eigenfrequencies, static drive reaction, a time run, refusals.
add_executable(shaft_modal_reduction_tests shaft_modal_reduction_test.cc)
target_link_libraries(shaft_modal_reduction_tests PRIVATE GTest::gtest_main rotordem_api
  rotordem_core rotordem_warnings)
target_compile_definitions(shaft_modal_reduction_tests PRIVATE
  ROTORDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(shaft_modal_reduction_tests DISCOVERY_TIMEOUT 60
  PROPERTIES TIMEOUT 300 LABELS unit)
