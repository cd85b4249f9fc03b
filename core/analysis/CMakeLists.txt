# rotordem_analysis: motion analysis on sampled trajectories (std + Eigen only).
add_library(rotordem_analysis INTERFACE)
target_include_directories(rotordem_analysis INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(rotordem_analysis INTERFACE Eigen3::Eigen)
