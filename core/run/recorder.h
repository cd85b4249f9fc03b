// Recorder: the series, section samples and statistics of a run's recorded window.
//
// Which series exist and when they are sampled comes from the registry (core/run/series.h):
// clear() makes one empty series per requested owner of every kind, and the run loop calls
// sample_states() (SeriesRate::state), sample_evaluations() (SeriesRate::evaluation) and
// section() (SeriesRate::section) at the times its method provides. Alongside: rub statistics
// per contact and the extremes of every moving element. Nothing is stored for outputs nobody
// asked for.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/model/model.h"
#include "core/model/state.h"
#include "core/model/workspace.h"
#include "core/run/run.h"
#include "core/run/series.h"

namespace rotordem::core {

// The owners (element, contact or bearing indices) of the series of `kind` that `out` asks
// for, in the order they are stored.
std::vector<int> requested_owners(const Model& m, const OutputRequest& out, SeriesKind kind);

// What a sample is taken from: the time, the positions and velocities at that time, and the
// workspace (spin phases, the per-interaction evaluation of the step).
struct SampleSource {
  const Model& m;
  const Workspace& ws;
  double t;
  const Eigen::VectorXd* q = nullptr;  // null for evaluation samples (they read ws only)
  const Eigen::VectorXd* v = nullptr;
};

class Recorder {
 public:
  Recorder(const Model& m, const RunConfig& cfg, int steps_per_revolution, RunResult& r);

  // Empties every series and statistic (the window (re)starts).
  void clear();
  // After a refinement: keep about the same number of samples per revolution.
  void retune(int steps_per_revolution);
  // The state at the start of the window (state series only).
  void begin(const State& s, const Workspace& ws);
  // The state after a fixed step of length dt; ws holds the evaluation at the step's start.
  void step(const State& s, const Workspace& ws, double dt);
  // An accepted adaptive step of length h (dopri5): rub statistics from its stages.
  void adaptive_step(const State& s, const Workspace& ws, double h);
  // An accepted implicit step of length h (bdf): rub statistics from the evaluation at its end
  // in ws (contact onsets are step ends: the solver's root finding stops there).
  void implicit_step(const State& s, const Workspace& ws, double h);

  // Samples of the state series at state s.
  void sample_states(const State& s, const Workspace& ws);
  // Samples of the evaluation series from the evaluation in ws (made at time t).
  void sample_evaluations(double t, const Workspace& ws);
  // Samples of the section series (q, v at time t).
  void section(const Eigen::VectorXd& q, const Eigen::VectorXd& v, double t, const Workspace& ws);
  bool wants(SeriesRate rate) const;

  void extremes(const State& s);
  // Rub statistics and extremes of the window of `revolutions` sections.
  void finish(double revolutions);

 private:
  struct Rub {
    std::int64_t impacts = 0;
    bool in_contact = false;
    double contact_time = 0.0, slip_time = 0.0;
    double impulse_current = 0.0, impulse_total = 0.0;
    double peak_force = 0.0, peak_penetration = 0.0;
  };

  void sample(SeriesRate rate, const SampleSource& source);
  void rub(std::size_t i, bool in, double peak_force, double peak_penetration, bool slip,
           double impulse, double dt);

  const Model& m_;
  RunResult& r_;
  int decimation_ = 1;
  int samples_per_rev_ = 0;
  std::array<std::vector<int>, kSeries.size()> owners_;  // per SeriesKind
  std::vector<Rub> rub_;
  std::int64_t steps_ = 0;
  double recorded_time_ = 0.0;
};

}  // namespace rotordem::core
