// Scale benchmark (not a test: it measures and prints): the cost of one time step against the
// number of DEM elements, for multi-span shafts built in code, from 3 to 1000 elements.
//
//   cmake --build BUILD --target scale_bench && BUILD/tests/bench/scale_bench [--repeats N]
//
// Families (uniform steel shaft D = 50 mm, beam intervals of 0.3 m, 4 per span):
//   springs    N shaft nodes (N = 3 ... 1000 elements), a spring-damper support every span,
//              unbalance at the first support; no housings, so elements = nodes;
//   oil_films  S spans, every support a journal in a pi-film bearing with a fixed housing,
//              a fixed seal ring around the first span's mid-node (open: its pass costs the
//              gap check only), unbalance at the first journal: 5 S + 3 elements.
// Per scene: one leapfrog and one RK4 integration at a fixed step (half the stability
// estimate of core/run/stability.h at 3000 rpm) and a warm-up; then `repeats` rounds in which every
// integration times one batch of steps (~20 ms of thread CPU time, immune to preemption on a
// loaded machine); the median per-step time is reported. All sizes run side by side, round
// by round, in one process. Fits: least squares t = a + b N (slope b per element) and the exponent p of
// log t = c + p log N over N >= 20 (below, the fixed per-step overhead dominates).
// Exit 1 if any run left the finite state (the numbers would be meaningless).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "core/model/compile.h"
#include "core/run/integrators/integrator.h"
#include "core/run/simulate.h"
#include "core/run/stability.h"
#include "core/model/workspace.h"

namespace {

using namespace rotordem;

constexpr double kInterval = 0.3;     // [m] beam interval
constexpr int kIntervalsPerSpan = 4;
constexpr double kDiameter = 0.05;    // [m]
constexpr double kClearance = 50e-6;  // [m] bearing radial clearance
constexpr double kRpm = 3000.0;
constexpr double kBatchSeconds = 0.02;  // target duration of one timed batch
constexpr int kWarmupSteps = 200;

core::ElementDesc disk(const std::string& name, core::SupportKind kind) {
  core::ElementDesc e;
  e.name = name;
  e.radius = 0.5 * kDiameter;
  e.mass = 0.8;
  e.polar_inertia = 2.5e-4;
  e.spin = core::SpinMode::driven;
  e.support.kind = kind;
  return e;
}

core::ShaftDesc shaft(int intervals) {
  core::ShaftDesc sh;
  sh.name = "shaft";
  core::ShaftSegmentDesc g;
  g.length = intervals * kInterval;
  g.outer_diameter = kDiameter;
  g.divisions = intervals;
  sh.segments = {g};
  sh.stiffness_proportional_damping = 2e-6;
  return sh;
}

// N shaft nodes on spring supports every span (and at the last node).
core::Scene springs(int nodes) {
  core::Scene s;
  s.name = "springs";
  const int intervals = nodes - 1;
  core::ShaftDesc sh = shaft(intervals);
  for (int k = 0; k <= intervals; k += kIntervalsPerSpan) {
    core::ElementDesc e = disk("support" + std::to_string(k), core::SupportKind::spring);
    e.support.stiffness_x = e.support.stiffness_y = 1e7;
    e.support.damping_x = e.support.damping_y = 1e3;
    s.elements.push_back(e);
    sh.stations.push_back({e.name, k * kInterval});
    if (k + kIntervalsPerSpan > intervals && k != intervals) k = intervals - kIntervalsPerSpan;
  }
  s.shafts = {sh};
  s.unbalances = {{"support0", 1e-3, 0.05, 0.0}};
  return s;
}

// S spans, a journal bearing at every support, an open seal around the first mid-span node.
core::Scene oil_films(int spans) {
  core::Scene s;
  s.name = "oil_films";
  core::ShaftDesc sh = shaft(spans * kIntervalsPerSpan);
  for (int i = 0; i <= spans; ++i) {
    const std::string j = "journal" + std::to_string(i), h = "housing" + std::to_string(i);
    s.elements.push_back(disk(j, core::SupportKind::free));
    core::ElementDesc ring = disk(h, core::SupportKind::fixed);
    ring.shape = core::ElementShape::ring;
    ring.radius = 0.5 * kDiameter + kClearance;
    ring.spin = core::SpinMode::none;
    s.elements.push_back(ring);
    sh.stations.push_back({j, i * kIntervalsPerSpan * kInterval});
    core::BearingDesc b;
    b.journal = j;
    b.housing = h;
    b.length = 0.025;
    b.diameter = kDiameter;
    b.clearance = kClearance;
    b.viscosity = 0.02;
    s.bearings.push_back(b);
  }
  s.elements.push_back(disk("seal_land", core::SupportKind::free));
  sh.stations.push_back({"seal_land", 0.5 * kIntervalsPerSpan * kInterval});
  core::ElementDesc seal = disk("seal", core::SupportKind::fixed);
  seal.shape = core::ElementShape::ring;
  seal.radius = 0.5 * kDiameter + 2e-4;
  seal.spin = core::SpinMode::none;
  s.elements.push_back(seal);
  s.contacts.push_back({"seal_land", "seal", {}});
  s.shafts = {sh};
  s.unbalances = {{"journal0", 1e-3, 0.05, 0.0}};
  return s;
}

struct Row {
  std::string family;
  int elements = 0, dofs = 0;
  double dt = 0.0;
  double leapfrog_ns = 0.0, rk4_ns = 0.0;  // median per step
  bool finite = true;
};

// CPU time of this thread [s]: immune to the preemption of a loaded machine, unlike wall time.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// One integration of one scene, kept alive between its timed batches.
struct Runner {
  std::shared_ptr<const core::Model> model;
  core::State state;
  core::Workspace ws;
  int batch = 0;
  std::vector<double> samples;  // [ns] per step, one per batch
  bool finite = true;

  Runner(std::shared_ptr<const core::Model> m, core::IntegratorKind kind, double dt)
      : model(std::move(m)), ws(*model) {
    core::RunConfig cfg;
    cfg.speed_rpm = kRpm;
    state = core::initial_state(*model, cfg);
    ws.drive.omega_run = ws.drive.omega_start = core::rpm_to_rad_s(kRpm);
    core::start_integration(*model, kind, dt, state, ws);
    for (int i = 0; i < kWarmupSteps; ++i) finite &= core::step(*model, state, ws);
    // Batch size from a calibration so that a batch lasts about kBatchSeconds of CPU.
    const double c0 = cpu_seconds();
    int calib = 0;
    while (cpu_seconds() - c0 < 0.2 * kBatchSeconds) {
      finite &= core::step(*model, state, ws);
      ++calib;
    }
    batch = std::max(10, 5 * calib);
  }
  void time_batch() {
    const double t0 = cpu_seconds();
    for (int i = 0; i < batch; ++i) finite &= core::step(*model, state, ws);
    samples.push_back((cpu_seconds() - t0) / batch * 1e9);
  }
  double median() const {
    std::vector<double> s = samples;
    std::nth_element(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2), s.end());
    return s[s.size() / 2];
  }
};

std::shared_ptr<const core::Model> compile_or_exit(const std::string& family,
                                                   const core::Scene& scene) {
  const core::CompileResult c = core::compile(scene);
  if (!c.ok()) {
    std::fprintf(stderr, "scale_bench: %s does not compile: %s: %s\n", family.c_str(),
                 c.errors[0].pointer.c_str(), c.errors[0].message.c_str());
    std::exit(2);
  }
  return c.model;
}

struct Fit {
  double intercept = 0.0, slope = 0.0;  // t = intercept + slope N
  double exponent = 0.0;                // log-log slope over N >= 20
};

Fit fit(const std::vector<Row>& rows, double Row::*value) {
  auto least_squares = [](const std::vector<double>& x, const std::vector<double>& y) {
    const double n = static_cast<double>(x.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      sx += x[i];
      sy += y[i];
      sxx += x[i] * x[i];
      sxy += x[i] * y[i];
    }
    const double b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    return std::make_pair((sy - b * sx) / n, b);
  };
  std::vector<double> x, y, lx, ly;
  for (const Row& r : rows) {
    x.push_back(r.elements);
    y.push_back(r.*value);
    if (r.elements >= 20) {
      lx.push_back(std::log(static_cast<double>(r.elements)));
      ly.push_back(std::log(r.*value));
    }
  }
  Fit f;
  std::tie(f.intercept, f.slope) = least_squares(x, y);
  f.exponent = least_squares(lx, ly).second;
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 9;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: scale_bench [--repeats N]\n");
      return 2;
    }
  }
  // Every scene and integrator set up first; then `repeats` rounds, each timing one batch of
  // every runner in turn, so that all sizes see the same machine load.
  struct Case {
    std::string family;
    core::Scene scene;
  };
  std::vector<Case> cases;
  for (int nodes : {3, 5, 10, 20, 50, 100, 200, 500, 1000}) {
    cases.push_back({"springs", springs(nodes)});
  }
  for (int spans : {1, 2, 4, 10, 20, 40, 100, 200}) cases.push_back({"oil_films", oil_films(spans)});
  std::vector<Row> rows;
  std::vector<Runner> runners;
  runners.reserve(2 * cases.size());
  for (const Case& c : cases) {
    const auto model = compile_or_exit(c.family, c.scene);
    Row r;
    r.family = c.family;
    r.elements = model->num_elements;
    r.dofs = model->num_dof;
    r.dt = core::estimate_step(*model, core::rpm_to_rad_s(kRpm), 0.5).dt;
    rows.push_back(r);
    runners.emplace_back(model, core::IntegratorKind::leapfrog, r.dt);
    runners.emplace_back(model, core::IntegratorKind::rk4, r.dt);
  }
  for (int rep = 0; rep < repeats; ++rep) {
    for (Runner& run : runners) run.time_batch();
  }
  std::vector<std::vector<Row>> families(2);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].leapfrog_ns = runners[2 * i].median();
    rows[i].rk4_ns = runners[2 * i + 1].median();
    rows[i].finite = runners[2 * i].finite && runners[2 * i + 1].finite;
    families[rows[i].family == "springs" ? 0 : 1].push_back(rows[i]);
  }
  std::printf("| family | elements | DOFs | dt [s] | leapfrog [us/step] | RK4 [us/step] | "
              "leapfrog [ns/(step element)] | RK4 [ns/(step element)] |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
  bool finite = true;
  for (const std::vector<Row>& fam : families) {
    for (const Row& r : fam) {
      std::printf("| %s | %d | %d | %.3g | %.3f | %.3f | %.1f | %.1f |\n", r.family.c_str(),
                  r.elements, r.dofs, r.dt, r.leapfrog_ns * 1e-3, r.rk4_ns * 1e-3,
                  r.leapfrog_ns / r.elements, r.rk4_ns / r.elements);
      finite &= r.finite;
    }
  }
  std::printf("\n| family | integrator | fit t = a + b N: a [us] | b [ns/element] | "
              "log-log exponent (N >= 20) |\n|---|---|---:|---:|---:|\n");
  for (const std::vector<Row>& fam : families) {
    for (auto [name, member] : {std::make_pair("leapfrog", &Row::leapfrog_ns),
                                std::make_pair("RK4", &Row::rk4_ns)}) {
      const Fit f = fit(fam, member);
      std::printf("| %s | %s | %.3f | %.1f | %.3f |\n", fam[0].family.c_str(), name,
                  f.intercept * 1e-3, f.slope, f.exponent);
    }
  }
  if (!finite) {
    std::fprintf(stderr, "scale_bench: a run left the finite state; the timings are invalid\n");
    return 1;
  }
  return 0;
}
