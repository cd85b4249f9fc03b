// Gravity (paper eq. 30, the -m_i g term), generalised to any in-plane direction:
//   F = m g   [N], g [m/s^2] from the scene (default (0, -9.81): y points up).
// compile() folds it into Model::gravity_force, one constant per translational DOF, so the
// step only adds a precomputed vector.
#pragma once

#include <Eigen/Core>

#include "core/model/model.h"

namespace rotordem::core {

// The first stage of the force sum: f = m g (precomputed per DOF).
inline void set_gravity_force(const Model& m, Eigen::VectorXd& f) { f = m.gravity_force; }

inline double gravity_energy(const Model& m, const Eigen::VectorXd& q) {
  return -m.gravity_force.dot(q);  // V = -m g . x
}

}  // namespace rotordem::core
