// Torsion spring-damper K_G-C_G between the spins of two shaft elements (paper eq. 32).
//
// M_a = -K_G (phi_a - phi_b) - C_G (w_a - w_b),   M_b = -M_a        [N m]
// K_G [N m/rad], C_G [N m s/rad]; phi spin angles [rad], w spin rates [rad/s].
// Eq. (32) writes the incremental form M = K_G dphi - C_G dphi/dt per step; the total-angle
// form above is the same spring without round-off accumulation.
#pragma once

#include <Eigen/Core>

#include "core/forces/force_frame.h"
#include "core/model/model.h"

namespace rotordem::core {

inline double torsion_moment(const TorsionLink& l, double dphi, double dw) {
  return -l.k * dphi - l.c * dw;  // on a; dphi = phi_a - phi_b
}

// The torsion-link pool: equal and opposite moments on the spins of both ends (a driven end
// passes its moment to the drive). Defined in torsion.cc.
void add_torsion_moments(const Model& m, const ForceFrame& fr, Workspace& ws, Eigen::VectorXd& f);

inline double torsion_energy(const TorsionLink& l, double dphi) { return 0.5 * l.k * dphi * dphi; }

}  // namespace rotordem::core
