#include "core/study/campbell.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rotordem::core {

namespace {

CampbellSpeed at_speed(const Scene& scene, const Model& model, double rpm, int max_modes) {
  ModesOptions o;
  o.speed_rpm = rpm;
  o.max_modes = max_modes;
  o.fe_check = false;
  const ModesReport r = analyse_modes(scene, model, o);
  CampbellSpeed s;
  s.speed_rpm = rpm;
  for (const Mode& m : r.lateral.modes) {
    CampbellMode c;
    c.frequency_hz = m.frequency_hz;
    c.damping_ratio = m.damping_ratio;
    const double z = std::clamp(m.damping_ratio, -0.999999, 0.999999);
    c.log_decrement = 2.0 * std::numbers::pi * z / std::sqrt(1.0 - z * z);
    c.stable = m.stable;
    c.whirl = m.direction;
    s.stable = s.stable && m.stable;
    s.modes.push_back(c);
  }
  for (const BearingLinearisation& b : r.bearings) s.eccentricity.push_back(b.eccentricity);
  return s;
}

}  // namespace

CampbellResult campbell(const Scene& scene, const Model& model, const CampbellOptions& o) {
  if (!(o.from_rpm > 0.0) || !(o.to_rpm > o.from_rpm) || !(o.step_rpm > 0.0)) {
    throw std::invalid_argument("Campbell grid: needs 0 < from < to and step > 0 [rpm]");
  }
  CampbellResult out;
  const int n = static_cast<int>(std::floor((o.to_rpm - o.from_rpm) / o.step_rpm + 1e-9)) + 1;
  for (int i = 0; i < n; ++i) {
    out.speeds.push_back(at_speed(scene, model, o.from_rpm + i * o.step_rpm, o.max_modes));
  }
  if (out.speeds.back().speed_rpm < o.to_rpm - 1e-9) {
    out.speeds.push_back(at_speed(scene, model, o.to_rpm, o.max_modes));
  }
  // Critical speeds by rank and order.
  for (std::size_t i = 1; i < out.speeds.size(); ++i) {
    const CampbellSpeed& a = out.speeds[i - 1];
    const CampbellSpeed& b = out.speeds[i];
    const std::size_t ranks = std::min(a.modes.size(), b.modes.size());
    for (std::size_t r = 0; r < ranks; ++r) {
      for (const double k : o.orders) {
        const double ga = a.modes[r].frequency_hz - k * a.speed_rpm / 60.0;
        const double gb = b.modes[r].frequency_hz - k * b.speed_rpm / 60.0;
        if ((ga < 0.0) == (gb < 0.0)) continue;
        CriticalSpeed c;
        c.mode_rank = static_cast<int>(r);
        c.order = k;
        const double t = ga / (ga - gb);
        c.speed_rpm = a.speed_rpm + t * (b.speed_rpm - a.speed_rpm);
        c.frequency_hz = k * c.speed_rpm / 60.0;
        c.whirl = t < 0.5 ? a.modes[r].whirl : b.modes[r].whirl;
        out.critical_speeds.push_back(c);
      }
    }
  }
  // Stability threshold: the first stable -> unstable interval, bisected.
  for (std::size_t i = 1; i < out.speeds.size(); ++i) {
    if (!(out.speeds[i - 1].stable && !out.speeds[i].stable)) continue;
    double lo = out.speeds[i - 1].speed_rpm, hi = out.speeds[i].speed_rpm;
    CampbellSpeed unstable = out.speeds[i];
    while (hi - lo > o.threshold_tolerance_rpm) {
      const double mid = 0.5 * (lo + hi);
      CampbellSpeed s = at_speed(scene, model, mid, o.max_modes);
      if (s.stable) {
        lo = mid;
      } else {
        hi = mid;
        unstable = std::move(s);
      }
    }
    out.threshold_found = true;
    out.threshold_rpm = 0.5 * (lo + hi);
    out.threshold_uncertainty_rpm = 0.5 * (hi - lo);
    for (const CampbellMode& m : unstable.modes) {
      if (!m.stable) {
        out.threshold_whirl_ratio = m.frequency_hz / (unstable.speed_rpm / 60.0);
        break;
      }
    }
    break;
  }
  if (!out.speeds.empty() && !out.speeds.front().stable) {
    out.warnings.push_back("already unstable at the first speed: the threshold is below the grid");
  }
  return out;
}

}  // namespace rotordem::core
