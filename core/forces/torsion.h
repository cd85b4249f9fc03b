// Torsion spring-damper K_G-C_G between the spins of two shaft elements (paper eq. 32).
//
// M_a = -K_G (phi_a - phi_b) - C_G (w_a - w_b),   M_b = -M_a        [N m]
// K_G [N m/rad], C_G [N m s/rad]; phi spin angles [rad], w spin rates [rad/s].
// Eq. (32) writes the incremental form M = K_G dphi - C_G dphi/dt per step; the total-angle
// form above is the same spring without round-off accumulation.
#pragma once

#include "core/model/model.h"

namespace rotordem::core {

inline double torsion_moment(const TorsionLink& l, double dphi, double dw) {
  return -l.k * dphi - l.c * dw;  // on a; dphi = phi_a - phi_b
}

inline double torsion_energy(const TorsionLink& l, double dphi) { return 0.5 * l.k * dphi * dphi; }

}  // namespace rotordem::core
