# rotordem_api: scene/job JSON (nlohmann-json), validation with JSON Pointers, JSON Schemas,
# JSON and HDF5 result writers.
add_library(rotordem_api STATIC
  detail/compile_scene.cc
  detail/json_fields.cc
  job_json.cc
  json_text.cc
  result_hdf5.cc
  result_json.cc
  scene_json.cc
  schema.cc
  study_job.cc
  study_json.cc
  sweep_output.cc
  version.cc
)
target_include_directories(rotordem_api PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(rotordem_api SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_compile_definitions(rotordem_api PUBLIC ${HDF5_DEFINITIONS} ${HDF5_CXX_DEFINITIONS}
  PRIVATE ROTORDEM_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(rotordem_api
  PUBLIC rotordem_core nlohmann_json::nlohmann_json ${HDF5_CXX_LIBRARIES} ${HDF5_HL_LIBRARIES}
         ${HDF5_LIBRARIES}
  PRIVATE rotordem_warnings)

# Regenerates api/schema/*.schema.json from the field tables:
#   cmake --build BUILD --target rotordem_schema_gen && BUILD/api/rotordem_schema_gen api/schema
add_executable(rotordem_schema_gen tools/schema_gen.cc)
target_link_libraries(rotordem_schema_gen PRIVATE rotordem_api rotordem_warnings)
