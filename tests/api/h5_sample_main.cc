// api_h5_sample RUN.h5 [SWEEP.h5]: writes the synthetic run (tests/api/synthetic_result.h) with
// the HDF5 writer, and optionally a synthetic three-speed sweep file with the sweep writer, for
// check_h5.py (h5py) and check_h5_conventions.py (layout document, UDUNITS, xarray) to read.
#include <exception>
#include <iostream>
#include <nlohmann/json.hpp>

#include "api/result_hdf5.h"
#include "api/sweep_output.h"
#include "core/study/sweep.h"
#include "tests/api/synthetic_result.h"

namespace {

using rotordem::api::testing::synthetic_result;
using rotordem::api::testing::synthetic_scene;
namespace core = rotordem::core;

void write_sweep_sample(const char* path) {
  core::JobDesc job;
  job.name = "synthetic-sweep";
  job.scene = synthetic_scene();
  core::SweepResult result;
  result.threads = 1;
  const double speeds[] = {3000.0, 3500.0, 4000.0};
  for (int i = 0; i < 3; ++i) {
    core::SpeedResult s;
    s.speed_rpm = speeds[i];
    s.run = synthetic_result();
    s.run.speed_rpm = speeds[i];
    s.classification.status = core::analysis::Status::ok;
    s.classification.regime = core::analysis::period_regime(i + 1);
    s.classification.period = i + 1;
    s.classification.confidence = 0.9;
    s.observed_element = "rotor";
    s.length_scale = 2.0e-4;
    s.transient_revolutions = 100.0;
    s.transient_converged = true;
    result.speeds.push_back(std::move(s));
  }
  const nlohmann::json document = {{"name", job.name}};
  rotordem::api::write_sweep_hdf5(path, document, job, result);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::cerr << "usage: api_h5_sample RUN.h5 [SWEEP.h5]\n";
    return 2;
  }
  try {
    rotordem::api::write_run_file(argv[1], synthetic_scene(), synthetic_result());
    if (argc == 3) write_sweep_sample(argv[2]);
  } catch (const std::exception& e) {
    std::cerr << "api_h5_sample: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
