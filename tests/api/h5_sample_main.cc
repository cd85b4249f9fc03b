// api_h5_sample FILE: writes the synthetic run (tests/api/synthetic_result.h) with the HDF5
// writer, for check_h5.py (h5py) to read back.
#include <exception>
#include <iostream>

#include "api/result_hdf5.h"
#include "tests/api/synthetic_result.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: api_h5_sample FILE\n";
    return 2;
  }
  try {
    rotordem::api::write_run_file(argv[1], rotordem::api::testing::synthetic_scene(),
                                  rotordem::api::testing::synthetic_result());
  } catch (const std::exception& e) {
    std::cerr << "api_h5_sample: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
