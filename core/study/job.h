// A job: one scene run over a list of speeds, with analysis of the motion at each speed.
//
// The same document drives `rotordem sweep` and `POST /v1/jobs`. The parser (api/) fills
// JobDesc; core/study/sweep.h runs it.
#pragma once

#include <string>
#include <vector>

#include "core/run/run.h"
#include "core/model/scene.h"

namespace rotordem::core {

enum class SweepStart {
  cold,          // every speed starts from the scene's initial state
  continuation,  // every speed starts from the final state of the previous one
};

enum class SweepDirection { up, down };

struct SweepDesc {
  std::vector<double> speeds_rpm;  // expanded list (from/to/step is expanded by the parser)
  SweepStart start = SweepStart::cold;
  SweepDirection direction = SweepDirection::up;
};

enum class TransientMode {
  fixed,      // discard exactly discard_revolutions
  converged,  // discard at least discard_revolutions, then until the Poincare map has converged
};

struct RunLengthDesc {
  double revolutions = 256.0;            // revolutions kept (recorded) per speed
  TransientMode transient = TransientMode::converged;
  double discard_revolutions = 100.0;    // fixed: discarded; converged: minimum discarded
  double max_transient_revolutions = 2000.0;  // converged: cap on the discarded revolutions
  double convergence_tolerance = 1e-6;   // converged: Poincare-map change, units of clearance
};

// Which coordinates make the Poincare plane of the analysis and the bifurcation diagram.
enum class PoincarePlane { x_y, x_vx, y_vy };

struct AnalysisDesc {
  bool classify = true;       // regime: period-N, quasi-periodic, chaotic, diverged
  int max_period = 16;        // largest N tested for period-N
  bool lyapunov = true;       // largest Lyapunov exponent (two-trajectory Benettin)
  bool zero_one_test = true;  // Gottwald-Melbourne 0-1 test
  bool spectrum = true;       // FFT of the observed element's orbit
  std::string element;        // observed element; empty = first journal, else first unbalanced
  PoincarePlane plane = PoincarePlane::x_y;
};

struct JobDesc {
  std::string name;
  Scene scene;
  SweepDesc sweep;
  RunLengthDesc run;
  RunConfig numerics;  // integrator, dt, tolerance, safety factor, outputs (speed/length unused)
  AnalysisDesc analysis;
};

}  // namespace rotordem::core
