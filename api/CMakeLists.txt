# rotordem_api: scene/job JSON (nlohmann-json), validation with JSON Pointers, JSON and HDF5
# result writers.
