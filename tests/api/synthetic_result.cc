#include "tests/api/synthetic_result.h"

#include <cmath>
#include <numbers>

namespace rotordem::api::testing {

core::RunResult synthetic_result(core::RunStatus status) {
  const double omega = kSpeedRpm * 2.0 * std::numbers::pi / 60.0;  // [rad/s]
  core::RunResult r;
  r.status = status;
  r.integrator = core::IntegratorKind::leapfrog;
  r.speed_rpm = kSpeedRpm;
  r.dt = kDt;
  r.steps_per_revolution = 1000;
  r.step_limited_by = "contact rotor:case";
  r.steps = static_cast<std::int64_t>(kSeriesSamples);
  r.force_evaluations = 2 * r.steps;
  r.record_start_time = 0.0;
  r.end_time = kDt * static_cast<double>(kSeriesSamples);
  r.wall_time_s = 0.25;
  if (status == core::RunStatus::diverged) {
    r.divergence = {0.0999, 4.995, "rotor", "penetration beyond bound", 1.0e-6};
  }

  core::OrbitSeries orbit;
  orbit.element = "rotor";
  core::ContactSeries contact;
  contact.name = "rotor:case";
  core::BearingSeries bearing;
  bearing.name = "journal_left:housing_left";
  for (std::size_t i = 0; i < kSeriesSamples; ++i) {
    const double t = kDt * static_cast<double>(i);
    orbit.t.push_back(t);
    orbit.x.push_back(kOrbitAmplitude * std::cos(omega * t));
    orbit.y.push_back(kOrbitAmplitude * std::sin(omega * t));
    orbit.vx.push_back(-kOrbitAmplitude * omega * std::sin(omega * t));
    orbit.vy.push_back(kOrbitAmplitude * omega * std::cos(omega * t));
    orbit.spin_angle.push_back(omega * t);
    orbit.spin_rate.push_back(omega);
    contact.t.push_back(t);
    contact.normal_force.push_back(100.0 * static_cast<double>(i % 7));
    contact.tangential_force.push_back(10.0 * static_cast<double>(i % 7));
    contact.penetration.push_back(1.0e-7 * static_cast<double>(i % 7));
    contact.phase.push_back(static_cast<std::int8_t>(i % 3));
    bearing.t.push_back(t);
    bearing.force_x.push_back(50.0 * std::cos(omega * t));
    bearing.force_y.push_back(80.0 + 50.0 * std::sin(omega * t));
    bearing.eccentricity.push_back(0.5 + 0.1 * std::sin(omega * t));
  }
  core::PoincareSeries poincare;
  poincare.element = "rotor";
  const double period = 60.0 / kSpeedRpm;
  for (std::size_t k = 0; k < kPoincareSamples; ++k) {
    poincare.t.push_back(period * static_cast<double>(k));
    poincare.x.push_back(kOrbitAmplitude);
    poincare.y.push_back(0.0);
    poincare.vx.push_back(0.0);
    poincare.vy.push_back(kOrbitAmplitude * omega);
  }
  r.orbits.push_back(std::move(orbit));
  r.poincare.push_back(std::move(poincare));
  r.contacts.push_back(std::move(contact));
  r.bearings.push_back(std::move(bearing));
  r.rub.push_back({"rotor:case", 12, 0.12, 0.3, 0.4, 600.0, 1.5e-3, 6.0e-7});
  r.rub.push_back({"journal_left:housing_left", 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0});
  r.extremes.push_back({"rotor", 1.0e-4, -1.0e-4, 1.0e-4, -1.0e-4, 1.0e-4});
  r.extremes.push_back({"journal_left", 2.0e-5, -2.0e-5, 2.0e-5, -3.0e-5, 1.0e-5});
  r.warnings = {"dt reduced to the stability limit", "bearing L/D > 0.5"};
  r.final_state.t = r.end_time;
  r.final_state.step = r.steps;
  r.final_state.q = Eigen::VectorXd::LinSpaced(4, 0.0, 3.0e-5);
  r.final_state.v = Eigen::VectorXd::LinSpaced(4, 1.0, 4.0);
  r.final_state.v_half = Eigen::VectorXd::LinSpaced(4, 0.5, 3.5);
  r.final_state.contacts = {{12.5, true}, {0.0, false}};
  return r;
}

core::Scene synthetic_scene() {
  core::Scene scene;
  scene.name = "synthetic";
  core::ElementDesc rotor;
  rotor.name = "rotor";
  rotor.mass = 1.0;
  rotor.radius = 0.05;
  rotor.spin = core::SpinMode::driven;
  core::ElementDesc ring;
  ring.name = "case";
  ring.shape = core::ElementShape::ring;
  ring.radius = 0.0501;
  ring.support.kind = core::SupportKind::fixed;
  scene.elements = {rotor, ring};
  core::ContactDesc contact;
  contact.inner = "rotor";
  contact.outer = "case";
  scene.contacts = {contact};
  scene.drive.speed_rpm = kSpeedRpm;
  return scene;
}

}  // namespace rotordem::api::testing
