// Drive: the prescribed spin of every `driven` element (paper: the rotating speed n).
//
// omega(t) ramps linearly from omega_start to omega_run over ramp_time, then stays constant:
//   omega(t) = omega_start + (omega_run - omega_start) t / T   (t < T),  omega_run after
//   phase(t) = integral of omega = omega_start t + (omega_run - omega_start) t^2/(2T)   (t < T)
//            = (omega_start + omega_run) T/2 + omega_run (t - T)                      (t >= T)
// Angles [rad], rates [rad/s], accelerations [rad/s^2], times [s].
#pragma once

namespace rotordem::core {

struct DriveProfile {
  double omega_start = 0.0;  // [rad/s]
  double omega_run = 0.0;    // [rad/s]
  double ramp_time = 0.0;    // [s]

  bool constant_at(double t) const { return ramp_time <= 0.0 || t >= ramp_time; }
  double omega(double t) const {
    if (constant_at(t)) return omega_run;
    return omega_start + (omega_run - omega_start) * t / ramp_time;
  }
  double accel(double t) const {
    return constant_at(t) ? 0.0 : (omega_run - omega_start) / ramp_time;
  }
  double phase(double t) const {
    if (ramp_time <= 0.0) return omega_run * t;
    if (t < ramp_time) return omega_start * t + 0.5 * (omega_run - omega_start) * t * t / ramp_time;
    return 0.5 * (omega_start + omega_run) * ramp_time + omega_run * (t - ramp_time);
  }
  // Time at which the phase reaches `target` (target >= 0; requires omega > 0 there).
  double time_of_phase(double target) const;
};

}  // namespace rotordem::core
