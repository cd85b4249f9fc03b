// The rub-impact Jeffcott rotor with gravity of issue 14 in Chu & Zhang's nondimensional form
// (xi = 0.05, k_r/k = 20, friction f = 0.1, e/delta = 0.4, G = g/(omega_n^2 delta) = 0.5, linear
// contact law without contact damping), and the sweep both of its tests run: shared by
// rub_gravity_test.cc (Coulomb sliding, F_T = f F_N) and adaptive_period_test.cc (with the
// incremental tangential spring K_s).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/study/sweep.h"
#include "test_scenes.h"

namespace rotordem::core::rub_jeffcott {

constexpr double kM = 1.0, kK = 1.0e6, kOmegaN = 1000.0, kDelta = 1.0e-4;
constexpr double kXi = 0.05, kBeta = 20.0, kF = 0.1, kRho = 0.4, kG = 0.5;

inline Scene scene(bool tangential_spring) {
  Scene s = testing::jeffcott(kM, kK, 2.0 * kXi * kM * kOmegaN, kRho * kDelta * kM);
  s.name = tangential_spring ? "rub_jeffcott_gravity_tangential" : "rub_jeffcott_gravity";
  s.elements.push_back(testing::ring("case", 0.05 + kDelta));
  ContactDesc c{"rotor", "case", {}};
  c.law.law = NormalLaw::linear;
  c.law.linear_stiffness = kBeta * kK;
  c.law.restitution = 1.0;  // the classic model has no contact damping
  c.law.friction = kF;
  c.law.tangential_spring = tangential_spring;
  s.contacts.push_back(c);
  s.gravity = {0.0, -kG * kOmegaN * kOmegaN * kDelta};
  return s;
}

// 300 revolutions discarded (up to 1500 for the transient), 128 kept, on 2 threads.
inline std::vector<SpeedResult> sweep_with(const std::shared_ptr<const Model>& model,
                                           const std::string& name, IntegratorKind kind,
                                           int steps_per_rev,
                                           const std::vector<double>& speeds_rpm) {
  JobDesc job;
  job.name = name;
  job.sweep.speeds_rpm = speeds_rpm;
  job.run.revolutions = 128;
  job.run.discard_revolutions = 300;
  job.run.max_transient_revolutions = 1500;
  job.numerics.integrator = kind;
  job.numerics.steps_per_revolution = steps_per_rev;
  job.analysis.element = "rotor";
  return run_sweep(job, model, 2).speeds;
}

}  // namespace rotordem::core::rub_jeffcott
