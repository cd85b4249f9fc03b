// The Craig-Bampton shaft reduction (core/model/shaft_modal_reduction.h) against the full model.
//
//   * Linear eigenfrequencies: the train of api/examples/turbine_generator.json with its
//     journals on stiff springs (lateral) and its generator held (torsion): the reduced pencil
//     (K_r, M_r) is a Rayleigh-Ritz projection of the full (K, M), so its frequencies lie above
//     the full model's and converge as the cutoff rises.
//   * Statics of torsion: a uniform torsional shaft driven at one end, twisted by theta at the
//     other: the drive's reaction is G J theta / L in both models (Psi is exact for statics).
//   * A time run of turbine_generator (seal rub, four films, torsion) against the full model.
//   * Bad options and bdf are refused with a reason; the full model is untouched.
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "api/scene_json.h"
#include "core/forces/dynamics.h"
#include "core/model/compile.h"
#include "core/model/shaft_modal_reduction.h"
#include "core/model/workspace.h"
#include "core/run/integrators/select.h"
#include "core/run/simulate.h"

namespace rotordem::test {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Journal springs of the lateral eigen test [N/m]: about a film's stiffness at design load.
constexpr double kJournalSpring = 5e7;
// Frequencies compared: those of the full model below this [Hz] (the train's first ~9 modes).
constexpr double kComparedHz = 1000.0;
// Rayleigh-Ritz: reduced >= full up to the eigensolver's rounding.
constexpr double kRitzSlack = 1e-9;
// At a 2 kHz cutoff the compared modes (< 1 kHz) are within this of the full model's (measured
// 0.94 %, on the modes near 1 kHz; at 8 kHz 0.076 %, at 500 Hz, Guyan alone, 6.7 %).
constexpr double kModeError2k = 1.5e-2;
// Torsion below 1 kHz at a 2 kHz cutoff: the first two modes (80, 217 Hz).
constexpr double kTorsionError2k = 2e-3;
// Static torsion: both models reproduce G J theta / L to rounding.
constexpr double kStaticTorque = 1e-9;

core::Model load_example(const std::string& name) {
  std::ifstream in(std::string(ROTORDEM_SOURCE_DIR) + "/api/examples/" + name + ".json");
  std::stringstream text;
  text << in.rdbuf();
  auto loaded = api::load_scene_text(text.str());
  if (!loaded.ok()) throw std::runtime_error("cannot load " + name);
  return *loaded.model;
}

std::vector<double> pencil_hz(const Eigen::MatrixXd& k, const Eigen::MatrixXd& m) {
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(k, m, Eigen::EigenvaluesOnly);
  std::vector<double> hz;
  for (int i = 0; i < es.eigenvalues().size(); ++i) {
    hz.push_back(std::sqrt(std::max(0.0, es.eigenvalues()[i])) / kTwoPi);
  }
  return hz;
}

// Full lateral pencil over the x DOFs of the shaft nodes, journals on springs.
void full_lateral(const core::Model& m, Eigen::MatrixXd* k, Eigen::MatrixXd* mass) {
  const core::ShaftOperator& s = m.shafts.at(0);
  const int n = static_cast<int>(s.nodes.size());
  *k = s.beam.stiffness_matrix();
  *mass = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    (*mass)(i, i) = 1.0 / m.inv_inertia[m.dof[s.nodes[i]]];
    for (const core::Bearing& b : m.bearings) {
      if (b.journal == s.nodes[i]) (*k)(i, i) += kJournalSpring;
    }
  }
}

void reduced_lateral(const core::Model& r, Eigen::MatrixXd* k, Eigen::MatrixXd* mass) {
  const core::ReducedBlock& b = r.reduced_blocks.at(0);
  ASSERT_TRUE(b.lateral);
  *k = b.stiffness;
  *mass = b.mass;
  for (const core::Bearing& bg : r.bearings) {
    const int i = (r.dof[bg.journal] - b.offset) / 2;
    ASSERT_GE(i, 0);
    ASSERT_LT(i, b.size - b.num_modes);
    (*k)(i, i) += kJournalSpring;
  }
}

TEST(ShaftModalReduction, LateralFrequenciesConvergeFromAboveOnTheTurbineTrain) {
  const core::Model full = load_example("turbine_generator");
  Eigen::MatrixXd kf, mf;
  full_lateral(full, &kf, &mf);
  const std::vector<double> exact = pencil_hz(kf, mf);
  double previous_worst = 1.0;
  for (double cutoff : {500.0, 2000.0, 8000.0}) {
    const core::Model r = core::reduce_shafts(full, {cutoff});
    Eigen::MatrixXd kr, mr;
    reduced_lateral(r, &kr, &mr);
    const std::vector<double> red = pencil_hz(kr, mr);
    double worst = 0.0;
    int compared = 0;
    for (std::size_t i = 0; i < exact.size() && i < red.size(); ++i) {
      if (exact[i] > kComparedHz) break;
      EXPECT_GE(red[i], exact[i] * (1.0 - kRitzSlack)) << "mode " << i << " cutoff " << cutoff;
      worst = std::max(worst, (red[i] - exact[i]) / exact[i]);
      ++compared;
    }
    std::printf("cutoff %.0f Hz: %d lateral modes kept, %d frequencies compared, worst %.3g "
                "(full %d DOF, reduced %d)\n",
                cutoff, r.reduction.lateral_modes, compared, worst, full.num_dof, r.num_dof);
    EXPECT_GE(compared, 3);
    EXPECT_LE(worst, previous_worst);
    if (cutoff == 2000.0) {
      EXPECT_LT(worst, kModeError2k);
    }
    previous_worst = worst;
  }
}

TEST(ShaftModalReduction, TorsionFrequenciesWithTheGeneratorHeld) {
  const core::Model full = load_example("turbine_generator");
  // Full torsion pencil over the free spin DOFs (the driven generator is held).
  const int nt = full.num_translational_dof, n = full.num_dof - nt;
  Eigen::MatrixXd kf = Eigen::MatrixXd::Zero(n, n), mf = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) mf(i, i) = 1.0 / full.inv_inertia[nt + i];
  for (const core::TorsionLink& l : full.torsion) {
    const int a = full.spin_dof[l.a] - nt, b = full.spin_dof[l.b] - nt;
    if (a >= 0) kf(a, a) += l.k;
    if (b >= 0) kf(b, b) += l.k;
    if (a >= 0 && b >= 0) kf(a, b) -= l.k, kf(b, a) -= l.k;
  }
  const std::vector<double> exact = pencil_hz(kf, mf);
  const core::Model r = core::reduce_shafts(full, {2000.0});
  ASSERT_EQ(r.reduced_blocks.size(), 2u);
  const core::ReducedBlock& b = r.reduced_blocks[1];
  ASSERT_FALSE(b.lateral);
  EXPECT_TRUE(b.driven);
  const std::vector<double> red = pencil_hz(b.stiffness, b.mass);
  int compared = 0;
  for (std::size_t i = 0; i < exact.size() && i < red.size(); ++i) {
    if (exact[i] > 1000.0) break;
    EXPECT_GE(red[i], exact[i] * (1.0 - kRitzSlack));
    EXPECT_LT((red[i] - exact[i]) / exact[i], kTorsionError2k) << "torsion mode " << i;
    ++compared;
  }
  EXPECT_GE(compared, 2);
  EXPECT_TRUE(std::isfinite(b.max_omega2) && b.max_omega2 > 0.0);
}

// A uniform torsional shaft, free disk "a" at z = 0 (twisted by theta), driven disk "b" at L.
core::Scene torsion_scene() {
  core::Scene s;
  s.name = "torsion_static";
  core::ShaftDesc sh;
  sh.name = "s";
  sh.torsion = true;
  core::ShaftSegmentDesc g;
  g.length = 1.0;
  g.outer_diameter = 0.05;
  g.divisions = 10;
  sh.segments.push_back(g);
  for (const char* name : {"a", "b"}) {
    core::ElementDesc e;
    e.name = name;
    e.mass = 5.0;
    e.polar_inertia = 0.01;
    e.radius = 0.1;
    e.spin = std::string(name) == "a" ? core::SpinMode::free : core::SpinMode::driven;
    e.support.kind = core::SupportKind::spring;
    e.support.stiffness_x = e.support.stiffness_y = 1e7;
    s.elements.push_back(e);
    sh.stations.push_back({name, std::string(name) == "a" ? 0.0 : 1.0});
  }
  s.shafts.push_back(sh);
  return s;
}

double drive_torque_at(const core::Model& m, const Eigen::VectorXd& q) {
  core::Workspace ws(m);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(m.num_dof), f(m.num_dof);
  core::evaluate_forces(m, 0.0, q, v, std::vector<core::ContactHistory>(m.contacts.size()), 0.0,
                        ws, f);
  return ws.drive_torque;
}

TEST(ShaftModalReduction, StaticTwistDriveReactionMatchesGJOverL) {
  const core::CompileResult c = core::compile(torsion_scene());
  ASSERT_TRUE(c.ok());
  const core::Model& full = *c.model;
  const double theta = 1e-3;
  const core::ShaftSegmentDesc g;  // defaults: the G of the scene's segment
  const double gj = g.shear_modulus * std::numbers::pi * std::pow(0.05, 4) / 32.0;
  const double expected = gj * theta / 1.0;
  // Full model: the static twist of a uniform shaft is linear in z.
  Eigen::VectorXd q = full.q0;
  const core::ShaftOperator& s = full.shafts[0];
  const std::vector<double>& z = s.beam.positions();
  for (std::size_t k = 0; k < s.nodes.size(); ++k) {
    const int d = full.spin_dof[s.nodes[k]];
    if (d >= 0) q[d] = theta * (1.0 - z[k]);
  }
  const double full_torque = drive_torque_at(full, q);
  // Reduced: the boundary angle alone; the static interior is Psi theta (modes at rest).
  const core::Model r = core::reduce_shafts(full, {5000.0});
  Eigen::VectorXd qr = r.q0;
  qr[r.spin_dof[r.element_index("a")]] = theta;
  const double reduced_torque = drive_torque_at(r, qr);
  // The moment on "b" from the twisted shaft is +GJ theta / L; the drive holds against it.
  EXPECT_NEAR(std::fabs(full_torque), expected, kStaticTorque * expected + 1e-12);
  EXPECT_NEAR(reduced_torque, full_torque, kStaticTorque * expected + 1e-12);
  EXPECT_EQ(r.element_index("s/node3"), -1);
}

TEST(ShaftModalReduction, RefusesBadOptionsAndScenesWithoutShafts) {
  const core::Model full = load_example("turbine_generator");
  for (double bad : {0.0, -10.0, std::nan("")}) {
    try {
      (void)core::reduce_shafts(full, {bad});
      ADD_FAILURE() << "cutoff " << bad << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("cutoff"), std::string::npos) << e.what();
    }
  }
  const core::Model reduced = core::reduce_shafts(full, {2000.0});
  EXPECT_THROW((void)core::reduce_shafts(reduced, {2000.0}), std::invalid_argument);
  const core::Model plain = load_example("jeffcott_rub");
  try {
    (void)core::reduce_shafts(plain, {2000.0});
    ADD_FAILURE() << "a scene without shafts was reduced";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no continuous shaft"), std::string::npos) << e.what();
  }
}

TEST(ShaftModalReduction, BdfRefusesAndAutomaticDoesNotPickIt) {
  const core::Model full = load_example("turbine_generator");
  const core::Model r = core::reduce_shafts(full, {2000.0});
  core::RunConfig cfg;
  cfg.revolutions = 1.0;
  cfg.integrator = core::IntegratorKind::bdf;
  const core::RunResult res = core::simulate(r, cfg);
  EXPECT_EQ(res.status, core::RunStatus::diverged);
  EXPECT_NE(res.divergence.reason.find("shaft-reduced"), std::string::npos) << res.divergence.reason;
  const core::IntegratorChoice choice = core::choose_integrator(r, cfg, 314.159);
  EXPECT_NE(choice.kind, core::IntegratorKind::bdf) << choice.reason;
}

// The reduced train against the full one over the first revolutions (seal rub, films,
// torsion), the same fixed-step leapfrog at the full model's step: journal_1 and hp_disk at each
// revolution's section. The transient from the compiled start is resolved by both; the
// difference is the truncation of the fixed-interface modes above the cutoff.
TEST(ShaftModalReduction, TurbineTrainRunFollowsTheFullModel) {
  const core::Model full = load_example("turbine_generator");
  const core::Model r = core::reduce_shafts(full, {4000.0});
  core::RunConfig cfg;
  cfg.revolutions = 3.0;
  cfg.integrator = core::IntegratorKind::leapfrog;
  cfg.outputs.poincare_elements = {"journal_1", "hp_disk", "exciter"};
  const core::RunResult a = core::simulate(full, cfg);
  cfg.steps_per_revolution = a.steps_per_revolution;  // same step: only the model differs
  const core::RunResult b = core::simulate(r, cfg);
  ASSERT_EQ(a.status, core::RunStatus::completed) << a.divergence.reason;
  ASSERT_EQ(b.status, core::RunStatus::completed) << b.divergence.reason;
  const double clearance = full.bearings[0].clearance;
  // Measured 17 Dec 2026 (cutoff 4 kHz, first 3 revolutions, transient from the compiled
  // start): journal_1 8.4e-4 C, hp_disk 2.1e-3 C, exciter 5.7e-3 C; the bound is 3.5x the worst.
  constexpr double kRunError = 2e-2;
  for (std::size_t p = 0; p < a.poincare.size(); ++p) {
    ASSERT_EQ(a.poincare[p].x.size(), b.poincare[p].x.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < a.poincare[p].x.size(); ++i) {
      worst = std::max(worst, std::hypot(a.poincare[p].x[i] - b.poincare[p].x[i],
                                         a.poincare[p].y[i] - b.poincare[p].y[i]));
    }
    std::printf("%s: section difference %.3g C over %zu revolutions\n",
                a.poincare[p].element.c_str(), worst / clearance, a.poincare[p].x.size());
    EXPECT_LT(worst / clearance, kRunError) << a.poincare[p].element;
  }
}

}  // namespace
}  // namespace rotordem::test
