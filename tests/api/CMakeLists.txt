# API tests: parsers, invalid examples, schemas, JSON and HDF5 writers.
include(GoogleTest)

add_executable(api_tests
  automatic_choice_test.cc
  examples_test.cc
  job_json_test.cc
  result_hdf5_test.cc
  result_json_test.cc
  scene_json_test.cc
  series_test.cc
  schema_test.cc
  synthetic_result.cc
  test_util.cc
)
target_compile_definitions(api_tests PRIVATE ROTORDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(api_tests PRIVATE rotordem_api GTest::gtest_main rotordem_warnings)
gtest_discover_tests(api_tests PROPERTIES LABELS unit)

# The cost estimate against measured runs (ratios timed side by side: slow).
add_executable(api_cost_tests cost_estimate_test.cc test_util.cc)
target_compile_definitions(api_cost_tests PRIVATE ROTORDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(api_cost_tests PRIVATE rotordem_api GTest::gtest_main rotordem_warnings)
gtest_discover_tests(api_cost_tests PROPERTIES LABELS slow)

add_executable(api_h5_sample h5_sample_main.cc synthetic_result.cc)
target_link_libraries(api_h5_sample PRIVATE rotordem_api rotordem_warnings)

# The Python checks use Debian's interpreter by default: python3-jsonschema and python3-h5py
# install into /usr/bin/python3's site-packages, which a pyenv/venv python3 on PATH cannot see.
# They exit 77 (skipped, with the reason printed) when their module is missing.
if(EXISTS /usr/bin/python3)
  set(_rotordem_default_python /usr/bin/python3)
else()
  find_program(_rotordem_default_python python3)
endif()
set(ROTORDEM_TEST_PYTHON "${_rotordem_default_python}" CACHE FILEPATH
  "Python 3 with the jsonschema and h5py modules, for the API tests")

if(ROTORDEM_TEST_PYTHON)
  add_test(NAME api_schema_examples
    COMMAND ${ROTORDEM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_schema.py
            ${PROJECT_SOURCE_DIR}/api)
  set_tests_properties(api_schema_examples PROPERTIES SKIP_RETURN_CODE 77 LABELS unit)

  set(_rotordem_h5_sample ${CMAKE_CURRENT_BINARY_DIR}/api_h5_sample.h5)
  set(_rotordem_h5_sweep_sample ${CMAKE_CURRENT_BINARY_DIR}/api_h5_sweep_sample.h5)
  add_test(NAME api_hdf5_sample_write
    COMMAND api_h5_sample ${_rotordem_h5_sample} ${_rotordem_h5_sweep_sample})
  set_tests_properties(api_hdf5_sample_write PROPERTIES FIXTURES_SETUP api_h5_sample LABELS unit)
  add_test(NAME api_hdf5_h5py
    COMMAND ${ROTORDEM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_h5.py ${_rotordem_h5_sample})
  set_tests_properties(api_hdf5_h5py PROPERTIES FIXTURES_REQUIRED api_h5_sample
    SKIP_RETURN_CODE 77 LABELS unit)

  # The layout document against the files (both ways), UDUNITS-2 units (libudunits2), and
  # xarray opening the groups with named dimensions (python3-xarray, python3-h5netcdf).
  foreach(_mode layout udunits xarray)
    set(_args ${_rotordem_h5_sample} ${_rotordem_h5_sweep_sample})
    if(_mode STREQUAL "layout")
      list(PREPEND _args ${PROJECT_SOURCE_DIR}/api/HDF5_LAYOUT.md)
    endif()
    add_test(NAME api_hdf5_${_mode}
      COMMAND ${ROTORDEM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_h5_conventions.py
              ${_mode} ${_args})
    set_tests_properties(api_hdf5_${_mode} PROPERTIES FIXTURES_REQUIRED api_h5_sample
      SKIP_RETURN_CODE 77 LABELS unit)
  endforeach()

  # clients/plot_sweep.py on the synthetic sweep (HDF5 and JSON) and on wrong inputs.
  add_test(NAME plot_sweep
    COMMAND ${ROTORDEM_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_plot_sweep.py
            ${PROJECT_SOURCE_DIR}/clients/plot_sweep.py ${_rotordem_h5_sweep_sample})
  set_tests_properties(plot_sweep PROPERTIES FIXTURES_REQUIRED api_h5_sample
    SKIP_RETURN_CODE 77 TIMEOUT 180 LABELS unit)
endif()
