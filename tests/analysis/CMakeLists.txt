# Motion-analysis tests: signals with known answers (maps, flows integrated in the tests).
include(GoogleTest)

add_executable(analysis_tests
  classify_test.cc
  fft_test.cc
  fraction_test.cc
  lyapunov_test.cc
  poincare_test.cc
  signals.cc
  spectrum_test.cc
  wasserstein_test.cc
  zero_one_test.cc
)
target_link_libraries(analysis_tests PRIVATE GTest::gtest_main rotordem_analysis rotordem_warnings)
gtest_discover_tests(analysis_tests PROPERTIES LABELS unit)
