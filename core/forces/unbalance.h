// Unbalance force (paper eq. 30, the exciting force F_xe, F_ye).
//
// An unbalance mass m_u at radius e, at angle theta = phi + phase on an element spinning with
// rate w = dphi/dt and angular acceleration a = dw/dt, pushes the element centre with
//   F_x = m_u e (w^2 cos theta + a sin theta),   F_y = m_u e (w^2 sin theta - a cos theta)   [N]
// (minus m_u times the acceleration of the unbalance relative to the centre). The a-terms
// matter during run-up and for free-spin elements. The unbalance mass is taken as part of
// the element's mass and polar inertia.
#pragma once

#include <Eigen/Core>

#include "core/forces/force_frame.h"
#include "core/model/model.h"

namespace rotordem::core {

// cos_theta, sin_theta of theta = phi + phase.
inline void unbalance_force(const Unbalance& u, double cos_theta, double sin_theta, double w,
                            double a, double* fx, double* fy) {
  const double w2 = w * w;
  *fx = u.me * (w2 * cos_theta + a * sin_theta);
  *fy = u.me * (w2 * sin_theta - a * cos_theta);
}

// The unbalance pool: driven elements take the drive phase from the workspace's rotation
// recurrence (Workspace::trig_*), free ones their spin DOF. Defined in unbalance.cc.
void add_unbalance_forces(const Model& m, const ForceFrame& fr, Workspace& ws, Eigen::VectorXd& f);

}  // namespace rotordem::core
