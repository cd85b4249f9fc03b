#include "core/model/drive.h"

#include <cmath>

namespace rotordem::core {

double DriveProfile::time_of_phase(double target) const {
  const double ramp_phase = ramp_time > 0.0 ? 0.5 * (omega_start + omega_run) * ramp_time : 0.0;
  if (ramp_time <= 0.0 || target >= ramp_phase) {
    return (ramp_time > 0.0 ? ramp_time : 0.0) + (target - ramp_phase) / omega_run;
  }
  // Solve omega_start t + a t^2 / 2 = target with a = (omega_run - omega_start) / T.
  const double a = (omega_run - omega_start) / ramp_time;
  if (a == 0.0) return target / omega_start;
  const double disc = omega_start * omega_start + 2.0 * a * target;
  return (-omega_start + std::sqrt(disc)) / a;
}

}  // namespace rotordem::core
