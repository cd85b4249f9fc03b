// Scenes built in code for the core tests (the JSON examples are tested in tests/api).
#pragma once

#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "core/model/compile.h"
#include "core/model/scene.h"

namespace rotordem::core::testing {

inline ElementDesc disk(const std::string& name, double mass, double radius, SpinMode spin,
                        SupportKind support = SupportKind::free) {
  ElementDesc e;
  e.name = name;
  e.shape = ElementShape::disk;
  e.mass = mass;
  e.radius = radius;
  e.polar_inertia = 0.5 * mass * radius * radius;
  e.spin = spin;
  e.support.kind = support;
  return e;
}

inline ElementDesc ring(const std::string& name, double bore, SupportKind support = SupportKind::fixed) {
  ElementDesc e;
  e.name = name;
  e.shape = ElementShape::ring;
  e.mass = 10.0;
  e.radius = bore;
  e.spin = SpinMode::none;
  e.support.kind = support;
  return e;
}

// One journal of the Adiletta rig (reading A) carrying half the rotor: a driven disk
// "journal" of mass kMass [kg] and radius kR [m] in a fixed ring "housing", a short bearing
// (Capone film) of length kL [m], clearance kC [m], viscosity kMu [Pa s].
namespace half_rig_journal {
constexpr double kMass = 8.345, kR = 0.040, kL = 0.016, kC = 0.25e-3, kMu = 1.76e-2;

inline Scene scene() {
  Scene s;
  s.elements.push_back(disk("journal", kMass, kR, SpinMode::driven));
  s.elements.push_back(ring("housing", kR + kC));
  BearingDesc b;
  b.journal = "journal";
  b.housing = "housing";
  b.length = kL;
  b.diameter = 2 * kR;
  b.clearance = kC;
  b.viscosity = kMu;
  s.bearings.push_back(b);
  return s;
}
}  // namespace half_rig_journal

// Jeffcott rotor: disk `rotor` (mass m) on a massless shaft between two rigid bearings,
// modelled as two fixed journals with bending links k/2, c/2 each.
inline Scene jeffcott(double m, double k, double c, double unbalance_me) {
  Scene s;
  s.name = "jeffcott";
  s.gravity = {0.0, 0.0};
  s.elements.push_back(disk("rotor", m, 0.05, SpinMode::driven));
  s.elements.push_back(disk("bearing_a", 1.0, 0.01, SpinMode::driven, SupportKind::fixed));
  s.elements.push_back(disk("bearing_b", 1.0, 0.01, SpinMode::driven, SupportKind::fixed));
  s.bending_links.push_back({"bearing_a", "rotor", 0.5 * k, 0.5 * c});
  s.bending_links.push_back({"rotor", "bearing_b", 0.5 * k, 0.5 * c});
  if (unbalance_me > 0.0) s.unbalances.push_back({"rotor", 1.0, unbalance_me, 0.0});
  return s;
}

inline std::shared_ptr<const Model> compile_or_throw(const Scene& s) {
  CompileResult r = compile(s);
  if (!r.ok()) {
    std::string msg;
    for (const CompileIssue& e : r.errors) msg += e.pointer + ": " + e.message + "\n";
    throw std::runtime_error(msg);
  }
  return r.model;
}

inline double rad_s_to_rpm(double w) { return w * 60.0 / (2.0 * std::numbers::pi); }

}  // namespace rotordem::core::testing
