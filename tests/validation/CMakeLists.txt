# Independent reference model of the Adiletta rig (rigid rotor, Capone pi-film short bearings,
# RK4, shooting/Floquet). Shares no code with core/ or api/: only Eigen (and nlohmann_json for
# the CLI's output). The include root is this directory, so project headers are not reachable.
add_library(rotordem_reference STATIC
  reference/capone.cc
  reference/rigid_rotor.cc
  reference/floquet.cc
  reference/regime.cc
)
target_include_directories(rotordem_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rotordem_reference PUBLIC Eigen3::Eigen PRIVATE rotordem_warnings)

add_executable(reference_floquet reference/reference_floquet_main.cc)
target_link_libraries(reference_floquet PRIVATE rotordem_reference nlohmann_json::nlohmann_json
  rotordem_warnings)

include(GoogleTest)
add_executable(validation_reference_tests
  reference/capone_test.cc
  reference/rigid_rotor_test.cc
  reference/floquet_test.cc
  reference/regime_test.cc
)
target_link_libraries(validation_reference_tests PRIVATE rotordem_reference GTest::gtest_main
  rotordem_warnings)
# Suites whose name ends in "Slow" are labelled "slow" (ctest -LE slow skips them), the rest
# "validation". One label each: gtest_discover_tests (CMake 3.25) flattens list-valued properties.
gtest_discover_tests(validation_reference_tests TEST_FILTER "-*Slow.*" DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS validation)
gtest_discover_tests(validation_reference_tests TEST_FILTER "*Slow.*" DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS slow)

# The DEM (core + api) against the reference: same rig, period-doubling speed and regimes.
add_executable(validation_dem_tests dem_vs_reference_test.cc)
target_link_libraries(validation_dem_tests PRIVATE rotordem_api rotordem_core rotordem_reference
  GTest::gtest_main rotordem_warnings)
target_compile_definitions(validation_dem_tests PRIVATE ROTORDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(validation_dem_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation
  TIMEOUT 600)

# The bundled job's regimes (golden) and thread-count determinism.
add_executable(validation_sweep_tests sweep_regression_test.cc)
target_link_libraries(validation_sweep_tests PRIVATE rotordem_api rotordem_core
  GTest::gtest_main rotordem_warnings)
target_compile_definitions(validation_sweep_tests PRIVATE ROTORDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(validation_sweep_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation
  TIMEOUT 600)

add_executable(dem_floquet dem_floquet_main.cc)
target_link_libraries(dem_floquet PRIVATE rotordem_api rotordem_core rotordem_warnings)
