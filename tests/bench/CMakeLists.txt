# Benchmarks (not tests: they measure and write results; see README.md). Built on request:
#   cmake --build BUILD --target work_precision
# Other benchmark targets of this directory are listed below this one.
add_executable(work_precision EXCLUDE_FROM_ALL
  bench_scenes.cc
  work_precision.cc
)
target_include_directories(work_precision PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(work_precision PRIVATE ROTORDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(work_precision PRIVATE rotordem_stiff rotordem_api rotordem_core rotordem_warnings)

# Cost per step against the number of elements (tests/bench/SCALE.md):
#   cmake --build BUILD --target scale_bench && BUILD/tests/bench/scale_bench
add_executable(scale_bench EXCLUDE_FROM_ALL scale_bench.cc)
target_link_libraries(scale_bench PRIVATE rotordem_core rotordem_warnings)

# The cost of map_error() against the speed's run, dopri5 and bdf sweeps (README.md, issue 14):
#   cmake --build BUILD --target map_error_cost && BUILD/tests/bench/map_error_cost --repeats 3
add_executable(map_error_cost EXCLUDE_FROM_ALL map_error_cost.cc)
target_include_directories(map_error_cost PRIVATE ${PROJECT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/tests/stiff)
target_link_libraries(map_error_cost PRIVATE rotordem_stiff rotordem_core rotordem_test_scenes
  rotordem_warnings)
