// Campbell diagram: the damped lateral modes of core/study/modes.h (oil films linearised at the
// static equilibrium of each speed) on a grid of speeds, the critical speeds where a mode's
// frequency crosses an order of the running speed, and the stability threshold speed.
//
// Modes are followed across speeds by rank (the i-th lowest damped frequency at every speed):
// where two modes cross in frequency the ranks swap, so a curve is continuous in frequency but
// may change shape family there. Critical speed of mode i and order k: f_i(speed) = k speed/60,
// linear interpolation between grid speeds of f_i - k speed/60 (error O(step^2 f'')). The
// threshold speed: the lowest grid interval where the spectrum turns from stable to unstable,
// bisected with analyse_modes() to `threshold_tolerance_rpm`.
#pragma once

#include <string>
#include <vector>

#include "core/model/model.h"
#include "core/model/scene.h"
#include "core/study/modes.h"

namespace rotordem::core {

struct CampbellOptions {
  double from_rpm = 0.0, to_rpm = 0.0, step_rpm = 0.0;  // grid, from < to, step > 0
  int max_modes = 6;                                    // lowest damped modes per speed
  std::vector<double> orders{1.0};                      // running-speed orders for criticals
  double threshold_tolerance_rpm = 0.1;
};

struct CampbellMode {
  double frequency_hz = 0.0;
  double damping_ratio = 0.0;
  double log_decrement = 0.0;  // 2 pi zeta / sqrt(1 - zeta^2) (negative: growing)
  bool stable = true;
  std::string whirl;           // "forward" / "backward"
};

struct CampbellSpeed {
  double speed_rpm = 0.0;
  std::vector<CampbellMode> modes;  // by rank (ascending frequency)
  std::vector<double> eccentricity; // per bearing at the static equilibrium
  bool stable = true;
};

struct CriticalSpeed {
  int mode_rank = 0;   // 0-based
  double order = 1.0;
  double speed_rpm = 0.0;
  double frequency_hz = 0.0;
  std::string whirl;
};

struct CampbellResult {
  std::vector<CampbellSpeed> speeds;
  std::vector<CriticalSpeed> critical_speeds;
  bool threshold_found = false;
  double threshold_rpm = 0.0;        // lowest speed with an unstable mode (located)
  double threshold_uncertainty_rpm = 0.0;
  double threshold_whirl_ratio = 0.0;  // frequency of the destabilised mode / running speed
  std::vector<std::string> warnings;
};

// Throws std::invalid_argument for a bad grid, std::runtime_error from analyse_modes().
CampbellResult campbell(const Scene& scene, const Model& model, const CampbellOptions& options);

}  // namespace rotordem::core
