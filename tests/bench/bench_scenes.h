// Reference scenes of the work-precision benchmark (tests/bench/README.md): the bundled
// examples of api/examples/ with the changes each regime needs, and a multi-span rotor built in
// code when api/examples/turbine_generator.json is not there.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/model/model.h"
#include "core/model/scene.h"

namespace rotordem::bench {

struct BenchScene {
  std::string name;         // row key of the CSV
  std::string description;  // one line for the README table
  std::shared_ptr<const core::Model> model;
  core::Scene scene;
  double rpm = 0.0;
  std::string observed;     // element of the Poincare error
  double length = 0.0;      // [m] error unit (the clearance of the observed element)
  int discard = 0;          // transient revolutions
  int keep = 0;             // recorded revolutions (the last `compare` are compared)
  int compare = 16;
  int period = 1;           // expected period (P2: the error takes the better of both phases)
  bool chaotic = false;     // compare Poincare clouds (sliced W1) instead of points
  bool rub = false;         // report peak force and impulse per impact
};

// The examples directory (ROTORDEM_EXAMPLES or the source tree's api/examples).
std::filesystem::path examples_dir();

core::Scene load_scene_file(const std::filesystem::path& path);
std::shared_ptr<const core::Model> compile_scene(const core::Scene& s);

// The Adiletta rig of api/examples/adiletta_rig.json with rigid bending links (the rig's rotor
// is rigid; docs/physics.md §1.6).
core::Scene adiletta_rigid();
// jeffcott_rub.json, optionally with gravity (intermittent rub at the bottom of the orbit).
core::Scene jeffcott_rub(bool gravity);
// Two-span rotor on three oil-film bearings (a continuous shaft, two disks): turbine_generator.json
// when present.
core::Scene multi_span(std::string* source);

std::vector<BenchScene> all_scenes();

}  // namespace rotordem::bench
