// dem_floquet SCENE.json RPM [RPM ...]: Floquet multipliers of the DEM Period-1 orbit (RK4,
// 400 steps per revolution) at each speed, as JSON lines. A validation tool: the same numbers
// as core::period_one_orbit() gives the tests.
#include <complex>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "api/scene_json.h"
#include "core/study/floquet.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: dem_floquet SCENE.json RPM [RPM ...]\n";
    return 2;
  }
  std::ifstream in(argv[1]);
  std::ostringstream os;
  os << in.rdbuf();
  nlohmann::json doc = nlohmann::json::parse(os.str(), nullptr, false);
  if (doc.is_object() && doc.contains("scene")) doc = doc["scene"];  // a job: its scene
  const auto scene = rotordem::api::load_scene(doc);
  if (!scene.ok()) {
    for (const auto& e : scene.errors) std::cerr << e.pointer << ": " << e.message << "\n";
    return 1;
  }
  rotordem::core::FloquetOptions opt;
  const rotordem::core::State* guess = nullptr;
  rotordem::core::FloquetResult prev;
  for (int i = 2; i < argc; ++i) {
    const double rpm = std::atof(argv[i]);
    prev = rotordem::core::period_one_orbit(*scene.model, rpm, opt, guess);
    guess = prev.converged ? &prev.orbit : nullptr;
    nlohmann::json mu = nlohmann::json::array();
    for (const auto& m : prev.multipliers) mu.push_back({m.real(), m.imag()});
    std::cout << nlohmann::json{{"rpm", rpm},
                                {"converged", prev.converged},
                                {"max_modulus", prev.max_modulus},
                                {"stable", prev.converged && prev.max_modulus < 1.0},
                                {"multipliers_re_im", mu},
                                {"reason", prev.reason}}
                     .dump()
              << "\n";
  }
  return 0;
}
