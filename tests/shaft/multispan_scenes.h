// Compiled-scene fixtures for the multi-span tests: continuous shafts described as a user
// describes them (ShaftDesc segments and stations, supports as elements), compiled by
// core::compile(), so that the tests go through the whole path Scene -> Model -> analysis.
#pragma once

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/model/compile.h"
#include "core/model/scene.h"

namespace rotordem::test {

// How the span ends are held.
enum class Supports {
  fixed,    // a fixed disk station: a rigid pin (w = 0, free rotation)
  bearing,  // a free journal in an oil-film bearing with a fixed housing (pinned at rest)
  spring,   // a spring-supported journal (stiffness `support_stiffness` in x and y)
};

struct MultispanSpec {
  std::vector<double> spans;      // [m] one segment per span
  std::vector<double> diameters;  // [m] outer diameter of each span's segment
  double youngs_modulus = 2.1e11; // [Pa]
  double density = 7850.0;        // [kg/m^3]
  int divisions = 4;              // per span segment
  Supports supports = Supports::fixed;
  double support_stiffness = 0.0;  // [N/m] Supports::spring
  double journal_mass = 1.0;       // [kg] of a bearing or spring journal
  std::vector<double> loads;       // [m] absolute positions of the load disks "load0", ...
  double load_mass = 0.0;          // [kg] of each load disk (0: massless, needs density > 0)
};

inline double second_moment(double d) { return std::numbers::pi * std::pow(d, 4) / 64.0; }
inline double area(double d) { return 0.25 * std::numbers::pi * d * d; }

inline std::string support_name(std::size_t i) { return "support" + std::to_string(i); }
inline std::string load_name(std::size_t j) { return "load" + std::to_string(j); }

inline core::Scene multispan_scene(const MultispanSpec& spec) {
  core::Scene s;
  s.name = "multispan";
  s.gravity = {0.0, 0.0};
  core::ShaftDesc sh;
  sh.name = "shaft";
  double z = 0.0;
  std::vector<double> ends{0.0};
  for (std::size_t i = 0; i < spec.spans.size(); ++i) {
    core::ShaftSegmentDesc g;
    g.length = spec.spans[i];
    g.outer_diameter = spec.diameters[i];
    g.youngs_modulus = spec.youngs_modulus;
    g.density = spec.density;
    g.divisions = spec.divisions;
    sh.segments.push_back(g);
    z += spec.spans[i];
    ends.push_back(z);
  }
  const double r = 0.5 * spec.diameters.front();
  for (std::size_t i = 0; i < ends.size(); ++i) {
    core::ElementDesc e;
    e.name = support_name(i);
    e.radius = r;
    e.mass = spec.journal_mass;
    if (spec.supports == Supports::fixed) {
      e.support.kind = core::SupportKind::fixed;
    } else if (spec.supports == Supports::spring) {
      e.support.kind = core::SupportKind::spring;
      e.support.stiffness_x = e.support.stiffness_y = spec.support_stiffness;
    } else {
      e.spin = core::SpinMode::driven;
      core::ElementDesc h;
      h.name = "housing" + std::to_string(i);
      h.shape = core::ElementShape::ring;
      h.radius = r + 5e-5;
      h.support.kind = core::SupportKind::fixed;
      s.elements.push_back(h);
      core::BearingDesc b;
      b.journal = e.name;
      b.housing = h.name;
      b.length = 0.4 * 2.0 * r;
      b.diameter = 2.0 * r;
      b.clearance = 5e-5;
      b.viscosity = 0.02;
      s.bearings.push_back(b);
    }
    s.elements.push_back(e);
    sh.stations.push_back({e.name, ends[i]});
  }
  for (std::size_t j = 0; j < spec.loads.size(); ++j) {
    core::ElementDesc e;
    e.name = load_name(j);
    e.radius = r;
    e.mass = spec.load_mass;
    s.elements.push_back(e);
    sh.stations.push_back({e.name, spec.loads[j]});
  }
  s.shafts.push_back(sh);
  return s;
}

// compile() or throw with every error.
inline std::shared_ptr<const core::Model> compile_scene(const core::Scene& scene) {
  const core::CompileResult r = core::compile(scene);
  if (!r.ok()) {
    std::string all;
    for (const core::CompileIssue& e : r.errors) all += e.pointer + ": " + e.message + "\n";
    throw std::runtime_error("compile failed:\n" + all);
  }
  return r.model;
}

}  // namespace rotordem::test
