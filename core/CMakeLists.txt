# rotordem_core: the DEM engine. Depends on Eigen only (no JSON, Boost or HDF5).
#
# The folders follow the pipeline: model/ (scene -> compile() -> immutable Model, State,
# Workspace, shaft meshing and reduction), forces/ (one file per interaction law and their sum),
# run/ (integrators, one single-speed simulation, stability limits), study/ (jobs over speeds,
# modes, Floquet), analysis/ (classification of sampled motion, its own library).
add_subdirectory(analysis)

add_library(rotordem_core STATIC
  model/compile.cc
  model/drive.cc
  model/shaft_beam.cc
  model/shaft_reduction.cc
  model/shaft_modal_reduction.cc
  model/workspace.cc
  forces/bending.cc
  forces/dynamics.cc
  forces/hertz_contact.cc
  forces/oil_film.cc
  forces/shaft.cc
  forces/torsion.cc
  forces/unbalance.cc
  run/adaptive_step.cc
  run/fixed_step.cc
  run/implicit_step.cc
  run/integrators/dopri5.cc
  run/integrators/implicit.cc
  run/integrators/integrator.cc
  run/integrators/leapfrog.cc
  run/integrators/rk4.cc
  run/integrators/select.cc
  run/recorder.cc
  run/run_loop.cc
  run/simulate.cc
  run/variational.cc
  run/stability.cc
  study/campbell.cc
  study/continuation.cc
  study/floquet.cc
  study/modes.cc
  study/modes_assembly.cc
  study/modes_damped.cc
  study/modes_equilibrium.cc
  study/modes_linear.cc
  study/runup.cc
  study/sweep.cc
)
target_include_directories(rotordem_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rotordem_core PUBLIC Eigen3::Eigen rotordem_analysis Threads::Threads
  PRIVATE rotordem_warnings)
