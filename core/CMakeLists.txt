# rotordem_core: the DEM engine. Depends on Eigen only (no JSON, Boost or HDF5).
add_subdirectory(analysis)

add_library(rotordem_core STATIC
  compile.cc
  drive.cc
  dynamics.cc
  floquet.cc
  integrators/dopri5.cc
  integrators/integrator.cc
  integrators/leapfrog.cc
  integrators/rk4.cc
  integrators/select.cc
  modes_linear.cc
  shaft_beam.cc
  shaft_reduction.cc
  simulate.cc
  sweep.cc
  stability.cc
  workspace.cc
)
target_include_directories(rotordem_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rotordem_core PUBLIC Eigen3::Eigen rotordem_analysis Threads::Threads
  PRIVATE rotordem_warnings)
