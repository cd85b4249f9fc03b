# rotordem_analysis: motion analysis on sampled trajectories (std + Eigen only).
add_library(rotordem_analysis STATIC
  classify.cc
  common.cc
  fft.cc
  fraction.cc
  lyapunov.cc
  poincare.cc
  spectrum.cc
  wasserstein.cc
  zero_one.cc
)
target_include_directories(rotordem_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rotordem_analysis PUBLIC Eigen3::Eigen PRIVATE rotordem_warnings)
