// Work-precision benchmark of the integrators (not a test: it measures; see README.md).
//
//   work_precision scenes [--repeats N] [--only NAME] [--out DIR]  ladders per scene -> CSV
//   work_precision flip [--out DIR]       period-doubling speed per method vs 3825.88 rpm
//   work_precision cost [--out DIR]       cost per step vs one force evaluation; skips
//   work_precision sweep [--out DIR]      the bundled Adiletta sweep: targets and skips
//   work_precision stiff [--repeats N] [--tols LIST|none] [--cutoffs LIST|none] [--out DIR]
//                                         multi_span (turbine_generator.json): today's automatic
//                                         (the leapfrog it picks) against bdf and against the
//                                         automatic of the Craig-Bampton reduced model at each
//                                         cutoff [Hz] (core/model/shaft_modal_reduction.h),
//                                         interleaved; errors against the full model's reference
//
// Every run starts from the scene's initial state, discards the same transient and records
// the same revolutions; errors are against a very tight reference (dopri5, tolerance 1e-11)
// whose own disagreement with a second method (RK4 at 16384 steps/rev) is reported as the
// floor. Wall times are the median of the repeats on this machine (tests/bench/README.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Dense>

#include "api/job_json.h"
#include "core/analysis/wasserstein.h"
#include "core/forces/dynamics.h"
#include "core/study/floquet.h"
#include "core/run/integrators/integrator.h"
#include "core/run/integrators/select.h"
#include "core/run/simulate.h"
#include "core/run/stability.h"
#include "core/study/sweep.h"
#include "core/model/shaft_modal_reduction.h"
#include "core/model/workspace.h"
#include "stiff/cvode_solver.h"
#include "tests/bench/bench_scenes.h"

namespace rotordem::bench {
namespace {

using core::IntegratorKind;
using Clock = std::chrono::steady_clock;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// The independent reference's first period doubling of the rig, reading A (REFERENCE.md).
constexpr double kReferenceFlipRpm = 3825.88;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

struct Setting {
  IntegratorKind kind = IntegratorKind::leapfrog;
  int spr = 0;        // fixed steps per revolution (0: automatic step)
  double tol = 0.0;   // dopri5 tolerance
  std::string label() const {
    std::ostringstream os;
    if (kind == IntegratorKind::dopri5 || kind == IntegratorKind::automatic ||
        kind == IntegratorKind::bdf) {
      os << "tol=" << tol;
    } else if (spr > 0) {
      os << "spr=" << spr;
    } else {
      os << "auto-step";
    }
    return os.str();
  }
};

core::RunConfig run_config(const BenchScene& b, const Setting& s, int keep) {
  core::RunConfig cfg;
  cfg.speed_rpm = b.rpm;
  cfg.integrator = s.kind;
  cfg.steps_per_revolution = s.spr;
  cfg.tolerance = s.tol > 0.0 ? s.tol : 1e-6;
  cfg.discard_revolutions = b.discard;
  cfg.revolutions = keep;
  cfg.outputs.poincare_elements = {b.observed};
  cfg.outputs.orbit_elements = {b.observed};
  cfg.outputs.orbit_samples_per_revolution = 256;
  return cfg;
}

// Nondimensional Poincare points (x/L, y/L, vx/(L w), vy/(L w)) of the observed element.
Eigen::MatrixXd points(const core::RunResult& r, const BenchScene& b) {
  const double w = core::rpm_to_rad_s(b.rpm);
  for (const core::PoincareSeries& p : r.poincare) {
    if (p.element != b.observed) continue;
    Eigen::MatrixXd out(static_cast<Eigen::Index>(p.x.size()), 4);
    for (std::size_t k = 0; k < p.x.size(); ++k) {
      const Eigen::Index i = static_cast<Eigen::Index>(k);
      out(i, 0) = p.x[k] / b.length;
      out(i, 1) = p.y[k] / b.length;
      out(i, 2) = p.vx[k] / (b.length * w);
      out(i, 3) = p.vy[k] / (b.length * w);
    }
    return out;
  }
  return Eigen::MatrixXd(0, 4);
}

// Max over the last `compare` points of the max-norm difference, best phase of a period-n set.
double point_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref, int compare, int period) {
  const Eigen::Index n = std::min<Eigen::Index>({a.rows() - period, ref.rows(), compare});
  if (n <= 0) return std::numeric_limits<double>::infinity();
  double best = std::numeric_limits<double>::infinity();
  for (int shift = 0; shift < period; ++shift) {
    double worst = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) {
      const Eigen::Index ia = a.rows() - 1 - k - shift, ir = ref.rows() - 1 - k;
      worst = std::max(worst, (a.row(ia) - ref.row(ir)).cwiseAbs().maxCoeff());
    }
    best = std::min(best, worst);
  }
  return best;
}

double amplitude(const core::RunResult& r, const BenchScene& b) {
  for (const core::ElementExtremes& x : r.extremes) {
    if (x.element == b.observed) return 0.5 * std::max(x.max_x - x.min_x, x.max_y - x.min_y);
  }
  return 0.0;
}

const core::RubStats* rub_of(const core::RunResult& r, const BenchScene& b) {
  for (const core::RubStats& s : r.rub) {
    if (s.name.rfind(b.observed + ":", 0) == 0 && s.impacts > 0) return &s;
  }
  return nullptr;
}

double rel(double a, double ref) { return ref != 0.0 ? std::fabs(a / ref - 1.0) : std::fabs(a); }

double sw1(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const core::analysis::WassersteinResult w = core::analysis::sliced_wasserstein(a, b);
  return w.distance;
}

struct Row {
  std::string scene, method, setting;
  double steps_per_rev = 0, evals_per_rev = 0, wall_s = 0;
  double err_points = NAN, err_amplitude = NAN, err_peak = NAN, err_impulse = NAN;
  std::string status, note;
};

std::string status_name(core::RunStatus s) {
  switch (s) {
    case core::RunStatus::completed:
      return "completed";
    case core::RunStatus::diverged:
      return "diverged";
    case core::RunStatus::step_limit:
      return "step_limit";
    case core::RunStatus::cancelled:
      return "cancelled";
  }
  return "unknown";
}

void write_csv(const std::string& path, const std::vector<Row>& rows) {
  std::ofstream f(path);
  f << "scene,method,setting,steps_per_rev,evals_per_rev,wall_s,err_poincare,err_amplitude,"
       "err_peak_force,err_impulse,status,note\n";
  f.precision(6);
  for (const Row& r : rows) {
    f << r.scene << "," << r.method << "," << r.setting << "," << r.steps_per_rev << ","
      << r.evals_per_rev << "," << r.wall_s << "," << r.err_points << "," << r.err_amplitude
      << "," << r.err_peak << "," << r.err_impulse << "," << r.status << ",\"" << r.note
      << "\"\n";
  }
}

std::string arg(int argc, char** argv, const std::string& name, const std::string& fallback) {
  for (int i = 2; i + 1 < argc; ++i) {
    if (argv[i] == "--" + name) return argv[i + 1];
  }
  return fallback;
}

// ---------------------------------------------------------------- scenes
std::vector<Setting> ladder(const BenchScene& b) {
  std::vector<Setting> out;
  const bool stiff = b.name == "multi_span" || b.rub;
  const int lf_lo = stiff ? 256 : 64, lf_hi = b.chaotic ? 4096 : 16384;
  for (IntegratorKind k : {IntegratorKind::central_difference, IntegratorKind::leapfrog}) {
    out.push_back({k, 0, 0.0});
    for (int spr = lf_lo; spr <= lf_hi; spr *= 2) out.push_back({k, spr, 0.0});
  }
  for (int spr = stiff ? 256 : 32; spr <= (b.chaotic ? 2048 : 4096); spr *= 2) {
    out.push_back({IntegratorKind::rk4, spr, 0.0});
  }
  for (double tol : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9}) {
    out.push_back({IntegratorKind::dopri5, 0, tol});
  }
  for (double tol : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) {
    out.push_back({IntegratorKind::bdf, 0, tol});
  }
  out.push_back({IntegratorKind::automatic, 0, 1e-6});
  return out;
}

void bench_scene(const BenchScene& b, int repeats, const std::string& method_filter,
                 std::vector<Row>& rows) {
  std::cerr << "== " << b.name << ": " << b.description << "\n";
  const core::Model& m = *b.model;
  const int keep = b.keep;
  // Reference and its check.
  const Setting ref_set{IntegratorKind::dopri5, 0, 1e-11};
  const Setting chk_set{IntegratorKind::rk4, b.chaotic ? 4096 : 16384, 0.0};
  const core::RunResult ref = core::simulate(m, run_config(b, ref_set, keep));
  const core::RunResult chk = core::simulate(m, run_config(b, chk_set, keep));
  const Eigen::MatrixXd p_ref = points(ref, b), p_chk = points(chk, b);
  const double amp_ref = amplitude(ref, b);
  const core::RubStats* rub_ref = rub_of(ref, b);
  auto errors = [&](const core::RunResult& r, Row& row) {
    const Eigen::MatrixXd p = points(r, b);
    if (b.chaotic) {
      row.err_points = p.rows() > 0 ? sw1(p, p_ref) : NAN;
    } else {
      row.err_points = point_error(p, p_ref, b.compare, b.period);
    }
    row.err_amplitude = rel(amplitude(r, b), amp_ref);
    if (b.rub && rub_ref) {
      const core::RubStats* s = rub_of(r, b);
      row.err_peak = s ? rel(s->peak_normal_force, rub_ref->peak_normal_force) : NAN;
      row.err_impulse = s ? rel(s->mean_impulse_per_impact, rub_ref->mean_impulse_per_impact) : NAN;
    }
  };
  {
    Row floor;
    floor.scene = b.name;
    floor.method = "floor";
    floor.setting = "dopri5 1e-11 vs rk4 spr=" + std::to_string(chk_set.spr);
    errors(chk, floor);
    floor.status = "reference";
    if (b.chaotic) {
      const core::analysis::WassersteinResult nf =
          core::analysis::sliced_wasserstein_noise_floor(p_ref, p_ref);
      floor.note = "SW1 halves of the reference cloud (sampling noise) = " + std::to_string(nf.distance);
    }
    floor.steps_per_rev = ref.steps_per_revolution;
    floor.evals_per_rev = static_cast<double>(ref.force_evaluations) / (b.discard + keep);
    floor.wall_s = ref.wall_time_s;
    rows.push_back(floor);
    std::cerr << "  floor " << floor.err_points << " amp " << floor.err_amplitude << " peak "
              << floor.err_peak << " impulse " << floor.err_impulse << " " << floor.note << "\n";
  }
  for (const Setting& s : ladder(b)) {
    if (!method_filter.empty() &&
        ("," + method_filter + ",").find("," + std::string(core::integrator_name(s.kind)) + ",") ==
            std::string::npos) {
      continue;
    }
    std::vector<double> walls;
    core::RunResult r;
    for (int i = 0; i < repeats; ++i) {
      const auto t0 = Clock::now();
      r = core::simulate(m, run_config(b, s, keep));
      walls.push_back(seconds_since(t0));
    }
    Row row;
    row.scene = b.name;
    row.method = std::string(integrator_name(r.integrator)) + (s.kind == IntegratorKind::automatic ? "(auto)" : "");
    row.setting = s.label();
    row.steps_per_rev = static_cast<double>(r.steps) / (b.discard + keep);
    row.evals_per_rev = static_cast<double>(r.force_evaluations) / (b.discard + keep);
    row.wall_s = median(walls);
    row.status = status_name(r.status);
    if (r.status == core::RunStatus::completed) errors(r, row);
    for (const std::string& w : r.warnings) {
      if (w.rfind("under-resolved", 0) == 0 || w.rfind("the fixed step", 0) == 0) {
        row.note = "flagged " + w.substr(0, 40);
      }
    }
    if (r.status == core::RunStatus::diverged) row.note = r.divergence.reason.substr(0, 60);
    rows.push_back(row);
    std::fprintf(stderr, "  %-20s %-12s spr %8.1f ev/rev %8.1f wall %8.4f  P %9.3g A %9.3g F %9.3g J %9.3g %s\n",
                 row.method.c_str(), row.setting.c_str(), row.steps_per_rev, row.evals_per_rev,
                 row.wall_s, row.err_points, row.err_amplitude, row.err_peak, row.err_impulse,
                 row.note.c_str());
  }
}

int cmd_scenes(int argc, char** argv) {
  const int repeats = std::stoi(arg(argc, argv, "repeats", "3"));
  const std::string only = arg(argc, argv, "only", "");
  const std::string out = arg(argc, argv, "out", ".");
  for (const BenchScene& b : all_scenes()) {
    if (!only.empty() && b.name != only) continue;
    std::vector<Row> rows;
    bench_scene(b, repeats, arg(argc, argv, "method", ""), rows);
    write_csv(out + "/wp_" + b.name + ".csv", rows);
  }
  return 0;
}

// ---------------------------------------------------------------- flip (period doubling)
// Leading multipliers of the Period-1 orbit of the dopri5 map at `tol`: Newton on P(z) = z with
// the Jacobian by forward differences on the replayed step sequence of the orbit.
struct Dopri5Floquet {
  bool ok = false;
  double most_negative = 0.0;
  core::State orbit;
};
Dopri5Floquet dopri5_floquet(const core::Model& m, double rpm, double tol, const core::State* guess,
                             int warmup) {
  Dopri5Floquet out;
  const double w = core::rpm_to_rad_s(rpm);
  core::RevolutionAdvancer adv(m, IntegratorKind::dopri5, 0, w, tol);
  core::RunConfig cfg;
  cfg.speed_rpm = rpm;
  core::State s = guess ? *guess : core::initial_state(m, cfg);
  s.t = 0.0;
  s.step = 0;
  adv.prepare(s);
  for (int i = 0; i < warmup; ++i) {
    s.t = 0.0;
    if (!adv.advance(s)) return out;
  }
  const int n = m.num_dof;
  const double L = m.bearings.front().clearance;
  auto pack = [&](const core::State& x) {
    Eigen::VectorXd z(2 * n);
    for (int d = 0; d < n; ++d) {
      z[d] = x.q[d] / L;
      z[n + d] = x.v[d] / (L * w);
    }
    return z;
  };
  auto unpack = [&](const Eigen::VectorXd& z, core::State& x) {
    for (int d = 0; d < n; ++d) {
      x.q[d] = z[d] * L;
      x.v[d] = z[n + d] * L * w;
    }
  };
  constexpr double kDiff = 1e-7;
  Eigen::MatrixXd J(2 * n, 2 * n);
  for (int it = 0; it < 20; ++it) {
    core::State base = s;
    base.t = 0.0;
    core::State img = base;
    if (!adv.advance(img)) return out;
    const Eigen::VectorXd z = pack(base), pz = pack(img);
    for (int j = 0; j < 2 * n; ++j) {
      Eigen::VectorXd zj = z;
      zj[j] += kDiff;
      core::State x = base;
      unpack(zj, x);
      if (!adv.advance(x, true)) return out;
      J.col(j) = (pack(x) - pz) / kDiff;
    }
    // The adaptive map is smooth only to about its tolerance (its step sequence moves with z).
    const Eigen::VectorXd res = pz - z;
    if (res.cwiseAbs().maxCoeff() < std::max(1e-10, 10.0 * tol)) {
      out.ok = true;
      break;
    }
    const Eigen::VectorXd dz = (J - Eigen::MatrixXd::Identity(2 * n, 2 * n)).partialPivLu().solve(-res);
    unpack(z + dz, s);
  }
  if (!out.ok) return out;
  const Eigen::VectorXcd mu = J.eigenvalues();
  out.most_negative = 0.0;
  for (Eigen::Index i = 0; i < mu.size(); ++i) {
    if (std::fabs(mu[i].imag()) < 1e-9) out.most_negative = std::min(out.most_negative, mu[i].real());
  }
  out.orbit = s;
  return out;
}

double dopri5_flip(const core::Model& m, double tol) {
  double lo = 3700.0, hi = -1.0;
  core::State guess;
  bool have = false;
  for (double rpm = 3700.0; rpm <= 3950.0; rpm += 25.0) {
    const Dopri5Floquet f = dopri5_floquet(m, rpm, tol, have ? &guess : nullptr, have ? 30 : 400);
    if (!f.ok) return NAN;
    guess = f.orbit;
    have = true;
    if (f.most_negative < -1.0) {
      hi = rpm;
      break;
    }
    lo = rpm;
  }
  if (hi < 0.0) return NAN;
  while (hi - lo > 0.01) {
    const double mid = 0.5 * (lo + hi);
    const Dopri5Floquet f = dopri5_floquet(m, mid, tol, &guess, 30);
    if (!f.ok) return NAN;
    (f.most_negative < -1.0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

int cmd_flip(int argc, char** argv) {
  const std::string out = arg(argc, argv, "out", ".");
  const auto model = compile_scene(adiletta_rigid());
  std::ofstream f(out + "/flip.csv");
  f << "method,setting,flip_rpm,error_rpm,wall_s\n";
  auto report = [&](const std::string& method, const std::string& setting, double rpm, double wall) {
    f << method << "," << setting << "," << rpm << "," << rpm - kReferenceFlipRpm << "," << wall << "\n";
    std::fprintf(stderr, "  %-20s %-10s flip %10.3f rpm (error %+8.3f) %6.1f s\n", method.c_str(),
                 setting.c_str(), rpm, rpm - kReferenceFlipRpm, wall);
    f.flush();
  };
  for (IntegratorKind k : {IntegratorKind::central_difference, IntegratorKind::leapfrog,
                           IntegratorKind::rk4}) {
    const std::vector<int> ladder_spr = k == IntegratorKind::rk4
                                            ? std::vector<int>{32, 64, 128, 256}
                                            : std::vector<int>{128, 256, 512, 1024, 2048};
    for (int spr : ladder_spr) {
      core::FloquetOptions opt;
      opt.integrator = k;
      opt.steps_per_revolution = spr;
      const auto t0 = Clock::now();
      const auto c = core::period_doubling_speed(*model, 3700.0, 3950.0, 25.0, 0.01, opt);
      report(core::integrator_name(k), "spr=" + std::to_string(spr), c ? c->speed_rpm : NAN,
             seconds_since(t0));
    }
  }
  for (double tol : {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8}) {
    const auto t0 = Clock::now();
    std::ostringstream os;
    os << "tol=" << tol;
    report("dopri5", os.str(), dopri5_flip(*model, tol), seconds_since(t0));
  }
  return 0;
}

// ---------------------------------------------------------------- cost and skips
// ns per call of f, run for about `seconds`.
double ns_per_call(const std::function<void()>& f, double seconds = 0.3) {
  std::vector<double> samples;
  for (int rep = 0; rep < 5; ++rep) {
    long n = 0;
    const auto t0 = Clock::now();
    double el = 0.0;
    while (el < seconds / 5) {
      for (int i = 0; i < 1000; ++i) f();
      n += 1000;
      el = seconds_since(t0);
    }
    samples.push_back(el / static_cast<double>(n) * 1e9);
  }
  return median(samples);
}

// A state on the attractor of scene b (run with the automatic method).
core::State attractor_state(const BenchScene& b) {
  core::RunConfig cfg;
  cfg.speed_rpm = b.rpm;
  cfg.discard_revolutions = b.discard;
  cfg.revolutions = 4;
  return core::simulate(*b.model, cfg).final_state;
}

struct CostRow {
  std::string scene, what;
  double value = 0.0;
  std::string unit, note;
};

int cmd_cost(int argc, char** argv) {
  const std::string out = arg(argc, argv, "out", ".");
  std::vector<CostRow> rows;
  auto add = [&](const std::string& scene, const std::string& what, double v, const std::string& unit,
                 const std::string& note = "") {
    rows.push_back({scene, what, v, unit, note});
    std::fprintf(stderr, "  %-16s %-48s %12.4g %s %s\n", scene.c_str(), what.c_str(), v, unit.c_str(),
                 note.c_str());
  };
  for (const BenchScene& b : all_scenes()) {
    if (b.chaotic || b.name == "oil_p2") continue;
    const core::Model& m = *b.model;
    const double w = core::rpm_to_rad_s(b.rpm);
    const core::State s0 = attractor_state(b);
    // One force evaluation, t advancing by dt (drive rotation recurrence active).
    core::Workspace ws(m);
    ws.drive.omega_run = ws.drive.omega_start = w;
    const double dt = kTwoPi / w / 256;
    ws.set_step(dt);
    double t = s0.t;
    const double eval_ns = ns_per_call([&] {
      core::evaluate_forces(m, t, s0.q, s0.v, s0.contacts, dt, ws, ws.force);
      t += dt;
    });
    add(b.name, "one force evaluation", eval_ns, "ns");
    // The same without the rotation recurrence (direct cos/sin of the drive phase).
    ws.set_step(0.0);
    const double eval_trig_ns = ns_per_call([&] {
      core::evaluate_forces(m, t, s0.q, s0.v, s0.contacts, dt, ws, ws.force);
      t += dt;
    });
    add(b.name, "one force evaluation, direct cos/sin", eval_trig_ns, "ns");
    // One step of each fixed-step method (integrator alone, no run loop).
    for (IntegratorKind k : {IntegratorKind::central_difference, IntegratorKind::leapfrog,
                             IntegratorKind::rk4}) {
      core::State s = s0;
      core::Workspace w2(m);
      w2.drive = ws.drive;
      core::start_integration(m, k, dt, s, w2);
      const core::State keep = s;
      long count = 0;
      const double step_ns = ns_per_call([&] {
        core::step(m, s, w2);
        w2.refine = core::RefineReason::none;
        if (++count % 100000 == 0) s = keep;
      });
      add(b.name, std::string("one step, ") + core::integrator_name(k), step_ns, "ns",
          "x" + std::to_string(step_ns / eval_ns).substr(0, 4) + " of one evaluation");
    }
    // The whole run loop per step and per evaluation (automatic step, Poincare output only).
    for (IntegratorKind k : {IntegratorKind::leapfrog, IntegratorKind::dopri5}) {
      core::RunConfig cfg;
      cfg.speed_rpm = b.rpm;
      cfg.integrator = k;
      cfg.revolutions = 200;
      cfg.outputs.poincare_elements = {b.observed};
      std::vector<double> per_step, per_eval;
      for (int rep = 0; rep < 3; ++rep) {
        const core::RunResult r = core::simulate(m, cfg, &s0);
        per_step.push_back(r.wall_time_s / static_cast<double>(r.steps - s0.step) * 1e9);
        per_eval.push_back(r.wall_time_s / static_cast<double>(r.force_evaluations) * 1e9);
      }
      add(b.name, std::string("run loop per step, ") + core::integrator_name(k), median(per_step), "ns",
          "x" + std::to_string(median(per_step) / eval_ns).substr(0, 4) + " of one evaluation");
      add(b.name, std::string("run loop per evaluation, ") + core::integrator_name(k),
          median(per_eval), "ns",
          "x" + std::to_string(median(per_eval) / eval_ns).substr(0, 4) + " of one evaluation");
    }
  }
  // Gap bound: the cost of contact pairs that never close (the rig's three pairs are open).
  {
    core::Scene with = adiletta_rigid();
    core::Scene without = with;
    without.contacts.clear();
    const auto m1 = compile_scene(with), m2 = compile_scene(without);
    BenchScene b;
    b.model = m1;
    b.rpm = 3000.0;
    b.discard = 200;
    const core::State s0 = attractor_state(b);
    double cost[2];
    for (int i = 0; i < 2; ++i) {
      const core::Model& m = i == 0 ? *m1 : *m2;
      core::Workspace ws(m);
      const double w = core::rpm_to_rad_s(3000.0);
      ws.drive.omega_run = ws.drive.omega_start = w;
      ws.set_step(kTwoPi / w / 256);
      double t = 0.0;
      std::vector<core::ContactHistory> hist(m.contacts.size());
      cost[i] = ns_per_call([&] {
        core::evaluate_forces(m, t, s0.q, s0.v, hist, ws.dt, ws, ws.force);
        t += ws.dt;
      });
    }
    add("oil_p1", "evaluation with 3 open contact pairs", cost[0], "ns",
        std::to_string(m1->contacts.size()) + " pairs (2 bearing metal contacts + rotor-case)");
    add("oil_p1", "evaluation with the rotor-case pair removed", cost[1], "ns",
        std::to_string(m2->contacts.size()) + " pairs");
    add("oil_p1", "cost of one open pair per evaluation", cost[0] - cost[1], "ns");
  }
  // Outputs nobody asked for: the same run with every series stored.
  {
    BenchScene b = all_scenes().front();
    const core::State s0 = attractor_state(b);
    for (int all = 0; all < 2; ++all) {
      core::RunConfig cfg;
      cfg.speed_rpm = b.rpm;
      cfg.integrator = IntegratorKind::leapfrog;
      cfg.revolutions = 500;
      cfg.outputs.poincare_elements = {b.observed};
      if (all) {
        for (int e = 0; e < b.model->num_elements; ++e) {
          if (b.model->dof[e] >= 0) cfg.outputs.orbit_elements.push_back(b.model->element_names[e]);
        }
        cfg.outputs.contact_forces = cfg.outputs.bearing_forces = true;
      }
      std::vector<double> walls;
      std::size_t stored = 0;
      for (int rep = 0; rep < 3; ++rep) {
        const core::RunResult r = core::simulate(*b.model, cfg, &s0);
        walls.push_back(r.wall_time_s);
        stored = 0;
        for (const auto& o : r.orbits) stored += 7 * o.t.size();
        for (const auto& c : r.contacts) stored += 5 * c.t.size();
        for (const auto& c : r.bearings) stored += 4 * c.t.size();
        for (const auto& p : r.poincare) stored += 5 * p.t.size();
      }
      add("oil_p1", all ? "500 revs, every series stored" : "500 revs, Poincare only", median(walls),
          "s", std::to_string(stored) + " stored values");
    }
  }
  std::ofstream f(out + "/cost.csv");
  f << "scene,what,value,unit,note\n";
  for (const CostRow& r : rows) {
    f << r.scene << "," << r.what << "," << r.value << "," << r.unit << ",\"" << r.note << "\"\n";
  }
  return 0;
}

// ---------------------------------------------------------------- sweep targets
core::JobDesc sweep_job() {
  std::ifstream in(examples_dir() / "adiletta_sweep.json");
  std::ostringstream os;
  os << in.rdbuf();
  api::LoadResult<core::JobDesc> r = api::load_job_text(os.str());
  if (!r.ok()) throw std::runtime_error("adiletta_sweep.json: " + r.errors.front().message);
  core::JobDesc job = *r.value;
  for (core::BendingLinkDesc& l : job.scene.bending_links) l.rigid = true;
  return job;
}

bool same_results(const core::SweepResult& a, const core::SweepResult& b) {
  if (a.speeds.size() != b.speeds.size()) return false;
  for (std::size_t i = 0; i < a.speeds.size(); ++i) {
    const core::SpeedResult &x = a.speeds[i], &y = b.speeds[i];
    if (x.classification.regime != y.classification.regime) return false;
    if (x.run.poincare.size() != y.run.poincare.size()) return false;
    for (std::size_t p = 0; p < x.run.poincare.size(); ++p) {
      if (x.run.poincare[p].x != y.run.poincare[p].x || x.run.poincare[p].vy != y.run.poincare[p].vy) {
        return false;
      }
    }
  }
  return true;
}

int cmd_sweep(int argc, char** argv) {
  const std::string out = arg(argc, argv, "out", ".");
  const std::string method = arg(argc, argv, "integrator", "automatic");
  core::JobDesc job = sweep_job();
  if (method != "automatic") {
    job.numerics.integrator = method == "leapfrog" ? IntegratorKind::leapfrog
                              : method == "rk4"    ? IntegratorKind::rk4
                                                   : IntegratorKind::dopri5;
  }
  const auto model = compile_scene(job.scene);
  std::ofstream f(out + "/sweep.csv");
  auto summary = [&](const std::string& what, const core::SweepResult& r) {
    double transient = 0.0, steps = 0.0, evals = 0.0;
    int converged = 0;
    std::map<std::string, int> regimes;
    for (const core::SpeedResult& s : r.speeds) {
      transient += s.transient_revolutions;
      steps += static_cast<double>(s.run.steps);
      evals += static_cast<double>(s.run.force_evaluations);
      converged += s.transient_converged ? 1 : 0;
      ++regimes[s.classification.regime];
    }
    std::ostringstream reg;
    for (const auto& [k, v] : regimes) reg << k << ":" << v << " ";
    const std::string integrator =
        r.speeds.empty() ? "" : integrator_name(r.speeds.front().run.integrator);
    f << what << "," << integrator << "," << r.speeds.size() << "," << r.threads << ","
      << r.wall_time_s << "," << transient / static_cast<double>(r.speeds.size()) << ","
      << converged << "," << steps << "," << evals << ",\"" << reg.str() << "\"\n";
    f.flush();
    std::fprintf(stderr, "  %-34s %-8s %4zu speeds %d threads %7.2f s  transient %.0f revs/speed  %s\n",
                 what.c_str(), integrator.c_str(), r.speeds.size(), r.threads, r.wall_time_s,
                 transient / static_cast<double>(r.speeds.size()), reg.str().c_str());
  };
  f << "what,integrator,speeds,threads,wall_s,mean_transient_revs,transient_converged,steps,"
       "force_evaluations,regimes\n";
  // The target row: the median wall time of `repeats` identical runs.
  const int repeats = std::max(1, std::stoi(arg(argc, argv, "repeats", "3")));
  std::vector<double> walls;
  core::SweepResult two;
  for (int k = 0; k < repeats; ++k) {
    two = core::run_sweep(job, model, 2);
    walls.push_back(two.wall_time_s);
  }
  std::sort(walls.begin(), walls.end());
  two.wall_time_s = walls[walls.size() / 2];
  summary("cold, 2 threads (target < 10 s), median of " + std::to_string(repeats), two);
  for (double tol : {1e-5, 1e-4}) {
    core::JobDesc loose = job;
    loose.numerics.tolerance = tol;
    std::ostringstream what;
    what << "cold, 2 threads, tolerance " << tol;
    summary(what.str(), core::run_sweep(loose, model, 2));
  }
  {
    core::JobDesc lf = job;
    lf.numerics.integrator = IntegratorKind::leapfrog;
    summary("cold, 2 threads, leapfrog automatic step", core::run_sweep(lf, model, 2));
  }
  const core::SweepResult one = core::run_sweep(job, model, 1);
  summary("cold, 1 thread", one);
  std::fprintf(stderr, "  results identical for 1 and 2 threads: %s\n", same_results(one, two) ? "yes" : "NO");
  f << "identical_1_vs_2_threads," << (same_results(one, two) ? "yes" : "no") << ",,,,,,,,\n";
  {
    core::JobDesc cont = job;
    cont.sweep.start = core::SweepStart::continuation;
    summary("continuation (1 thread by design)", core::run_sweep(cont, model, 1));
  }
  {
    core::JobDesc fixed = job;
    fixed.run.transient = core::TransientMode::fixed;
    fixed.run.discard_revolutions = fixed.run.max_transient_revolutions;
    std::vector<double> sub;
    for (std::size_t i = 0; i < job.sweep.speeds_rpm.size(); i += 10) sub.push_back(job.sweep.speeds_rpm[i]);
    fixed.sweep.speeds_rpm = sub;
    core::JobDesc mon = job;
    mon.sweep.speeds_rpm = sub;
    summary("every 10th speed, monitor", core::run_sweep(mon, model, 2));
    summary("every 10th speed, fixed 2000-rev transient", core::run_sweep(fixed, model, 2));
  }
  {  // near the flip: the false-Period-2 guard
    core::JobDesc flip = job;
    flip.sweep.speeds_rpm.clear();
    for (double rpm = 3760.0; rpm <= 3860.0; rpm += 5.0) flip.sweep.speeds_rpm.push_back(rpm);
    const core::SweepResult r = core::run_sweep(flip, model, 2);
    summary("3760-3860 rpm in 5 rpm steps", r);
    for (const core::SpeedResult& s : r.speeds) {
      std::fprintf(stderr, "    %7.1f rpm  %-14s transient %6.0f revs  converged %d\n", s.speed_rpm,
                   s.classification.regime.c_str(), s.transient_revolutions, s.transient_converged);
      f << "flip_guard," << s.speed_rpm << "," << s.classification.regime << ","
        << s.transient_revolutions << "," << s.transient_converged << ",,,,,\n";
    }
  }
  return 0;
}

// multi_span side by side: the reference (dopri5 1e-11) once, then per repeat, interleaved,
// today's automatic (the leapfrog at its automatic step, which automatic picks there), the
// automatic of this build and bdf at each tolerance. Medians, errors and the ratio of wall
// times to today's automatic.
int cmd_stiff(int argc, char** argv) {
  const int repeats = std::stoi(arg(argc, argv, "repeats", "3"));
  const std::string out = arg(argc, argv, "out", ".");
  auto list = [&](const std::string& name, const std::string& fallback) {
    std::vector<double> values;
    const std::string text = arg(argc, argv, name, fallback);
    if (text == "none") return values;
    std::stringstream items(text);
    for (std::string item; std::getline(items, item, ',');) values.push_back(std::stod(item));
    return values;
  };
  const std::vector<double> tols = list("tols", "1e-3,1e-4,1e-5,1e-6");
  const std::vector<double> cutoffs = list("cutoffs", "1000,2000,4000");
  for (const BenchScene& b : all_scenes()) {
    if (b.name != "multi_span") continue;
    std::cerr << "== " << b.name << ": " << b.description << "\n";
    const core::Model& m = *b.model;
    const auto t_ref = Clock::now();
    const core::RunResult ref = core::simulate(m, run_config(b, {IntegratorKind::dopri5, 0, 1e-11}, b.keep));
    const Eigen::MatrixXd p_ref = points(ref, b);
    std::fprintf(stderr, "  reference dopri5 1e-11: %s, %.1f s\n", status_name(ref.status).c_str(),
                 seconds_since(t_ref));
    std::vector<Setting> settings = {{IntegratorKind::leapfrog, 0, 0.0},
                                     {IntegratorKind::automatic, 0, 1e-6}};
    std::vector<const core::Model*> models = {&m, &m};
    std::vector<std::string> suffix = {"", ""};
    for (double tol : tols) {
      settings.push_back({IntegratorKind::bdf, 0, tol});
      models.push_back(&m);
      suffix.push_back("");
    }
    // The reduced models (built once, outside the timing, as a job's compile is).
    std::vector<core::Model> reduced;
    reduced.reserve(cutoffs.size());
    for (double hz : cutoffs) {
      const auto t0 = Clock::now();
      reduced.push_back(core::reduce_shafts(m, {hz}));
      const core::ShaftReductionInfo& info = reduced.back().reduction;
      std::fprintf(stderr,
                   "  reduction at %.0f Hz: %d + %d modes, %d -> %d DOF, %.3f s (next dropped "
                   "%.0f / %.0f Hz)\n",
                   hz, info.lateral_modes, info.torsion_modes, m.num_dof, reduced.back().num_dof,
                   seconds_since(t0), info.lateral_dropped_min_hz, info.torsion_dropped_min_hz);
    }
    // Per cutoff: the method automatic picks for the reduced model, and the leapfrog at its
    // automatic step (today's full-model choice) on it.
    for (std::size_t k = 0; k < cutoffs.size(); ++k) {
      for (IntegratorKind kind : {IntegratorKind::automatic, IntegratorKind::leapfrog}) {
        settings.push_back({kind, 0, kind == IntegratorKind::automatic ? 1e-6 : 0.0});
        models.push_back(&reduced[k]);
        std::ostringstream os;
        os << " reduced " << cutoffs[k] << " Hz";
        suffix.push_back(os.str());
      }
    }
    std::vector<std::vector<double>> walls(settings.size());
    std::vector<core::RunResult> last(settings.size());
    for (int rep = 0; rep < repeats; ++rep) {
      for (std::size_t i = 0; i < settings.size(); ++i) {
        const auto t0 = Clock::now();
        last[i] = core::simulate(*models[i], run_config(b, settings[i], b.keep));
        walls[i].push_back(seconds_since(t0));
        std::fprintf(stderr, "  rep %d %-10s %-10s%s %8.2f s\n", rep, core::integrator_name(settings[i].kind),
                     settings[i].label().c_str(), suffix[i].c_str(), walls[i].back());
      }
    }
    std::vector<Row> rows;
    const double base = median(walls[0]);
    for (std::size_t i = 0; i < settings.size(); ++i) {
      const core::RunResult& r = last[i];
      Row row;
      row.scene = b.name;
      row.method = std::string(integrator_name(r.integrator)) +
                   (settings[i].kind == IntegratorKind::automatic ? "(auto)" : "") + suffix[i];
      row.setting = settings[i].label();
      row.steps_per_rev = static_cast<double>(r.steps) / (b.discard + b.keep);
      row.evals_per_rev = static_cast<double>(r.force_evaluations) / (b.discard + b.keep);
      row.wall_s = median(walls[i]);
      row.status = status_name(r.status);
      if (r.status == core::RunStatus::completed) {
        row.err_points = point_error(points(r, b), p_ref, b.compare, b.period);
      }
      std::ostringstream note;
      note << "wall ratio today's automatic / this = " << base / row.wall_s << "; repeats "
           << repeats;
      if (models[i] != &m) note << "; step limited by " << r.step_limited_by;
      row.note = note.str();
      rows.push_back(row);
      std::fprintf(stderr, "  %-14s %-10s spr %8.1f ev/rev %8.1f wall %8.2f s  P %9.3g  x%.2f  %s\n",
                   row.method.c_str(), row.setting.c_str(), row.steps_per_rev, row.evals_per_rev,
                   row.wall_s, row.err_points, base / row.wall_s, r.step_limited_by.c_str());
    }
    write_csv(out + "/wp_multi_span_stiff.csv", rows);
  }
  return 0;
}

}  // namespace
}  // namespace rotordem::bench

int main(int argc, char** argv) {
  using namespace rotordem::bench;
  rotordem::stiff::register_cvode();
  const std::string cmd = argc > 1 ? argv[1] : "";
  try {
    if (cmd == "scenes") return cmd_scenes(argc, argv);
    if (cmd == "flip") return cmd_flip(argc, argv);
    if (cmd == "cost") return cmd_cost(argc, argv);
    if (cmd == "sweep") return cmd_sweep(argc, argv);
    if (cmd == "stiff") return cmd_stiff(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "work_precision: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "usage: work_precision scenes|flip|cost|sweep|stiff [--out DIR] [--repeats N] [--only SCENE]\n";
  return 2;
}
