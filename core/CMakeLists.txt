# rotordem_core: the DEM engine. Depends on Eigen only (no JSON, Boost or HDF5).
add_subdirectory(analysis)

add_library(rotordem_core STATIC
  shaft_beam.cc
)
target_include_directories(rotordem_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rotordem_core PUBLIC Eigen3::Eigen rotordem_analysis Threads::Threads
  PRIVATE rotordem_warnings)
