# rotordem_core: the DEM engine. Depends on Eigen only (no JSON, Boost or HDF5).
add_subdirectory(analysis)

add_library(rotordem_core STATIC
  modes_linear.cc
  shaft_beam.cc
  shaft_reduction.cc
)
target_include_directories(rotordem_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rotordem_core PUBLIC Eigen3::Eigen rotordem_analysis Threads::Threads
  PRIVATE rotordem_warnings)
