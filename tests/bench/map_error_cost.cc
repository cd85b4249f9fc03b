// What map_error() (core/study/sweep.h) costs a sweep (issue 14): for each speed of a dopri5 rub
// sweep and a bdf sweep (the rub-impact Jeffcott with gravity of tests/stiff, with and without
// the tangential contact spring: automatic picks dopri5, resp. bdf), the speed as run_sweep runs
// it (its run's wall_time_s: the run with its transient monitor) and one map_error() from its
// final state (4 revolutions at the run's tolerance and 4 at 100x tighter), timed; a sweep
// speed calls it twice (the monitor's first look and the period test), so the cost per speed
// is 2 x map_error / run. Medians of --repeats.
//
//   cmake --build BUILD --target map_error_cost && BUILD/tests/bench/map_error_cost [--repeats 3]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "core/run/integrators/implicit.h"
#include "core/run/integrators/integrator.h"
#include "core/run/run.h"
#include "core/study/sweep.h"
#include "rub_jeffcott_gravity.h"
#include "stiff/cvode_solver.h"
#include "test_scenes.h"

namespace {

using namespace rotordem::core;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

void measure(const char* label, bool tangential, int repeats) {
  const auto model = testing::compile_or_throw(rub_jeffcott::scene(tangential));
  const std::vector<double> ratios = {0.90, 1.20};
  std::vector<double> speeds;
  for (double r : ratios) speeds.push_back(testing::rad_s_to_rpm(r * rub_jeffcott::kOmegaN));
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    std::vector<double> runs, maps;
    SpeedResult last;
    for (int rep = 0; rep < repeats; ++rep) {
      last = rub_jeffcott::sweep_with(model, label, IntegratorKind::automatic, 0, {speeds[i]})
                 .front();
      runs.push_back(last.run.wall_time_s);
      const auto t0 = std::chrono::steady_clock::now();
      const MapError me = map_error(*model, last.run.integrator, last.run.steps_per_revolution,
                                    last.run.final_state, model->element_index("rotor"),
                                    speeds[i] * 0.10471975511965977, rub_jeffcott::kDelta, 0.0);
      maps.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (!(me.poincare >= 0.0)) std::printf("  (map error not finite)\n");
    }
    const double revs = last.transient_revolutions + 128.0;
    std::printf("%-8s %s Omega/omega_n %.2f: %s, %.0f revolutions (transient %.0f%s), run %.3f s, "
                "map_error %.4f s (8 revolutions, 4 of them 100x tighter) = %.1f %% of the run; "
                "2 per speed: %.1f %%; regime %s\n",
                label, integrator_name(last.run.integrator), ratios[i],
                last.run.status == RunStatus::completed ? "completed" : "not completed", revs,
                last.transient_revolutions, last.transient_converged ? ", converged" : ", at the cap",
                median(runs), median(maps), 100.0 * median(maps) / median(runs),
                200.0 * median(maps) / median(runs), last.classification.regime.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3;
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], "--repeats") == 0) repeats = std::max(1, std::atoi(argv[i + 1]));
  }
  rotordem::stiff::register_cvode();
  measure("dopri5", true, repeats);
  measure("bdf", false, repeats);
  return 0;
}
