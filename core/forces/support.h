// Support spring-damper of an element to ground (bearing pedestal, foundation).
//
// F_x = -k_x (x - x_0) - c_x xdot,  F_y = -k_y (y - y_0) - c_y ydot   [N]
// k [N/m], c [N s/m], (x_0, y_0) the element's rest position [m].
#pragma once

#include <Eigen/Core>

#include "core/forces/force_frame.h"
#include "core/model/model.h"

namespace rotordem::core {

inline void support_force(const SupportSpring& s, double x, double y, double vx, double vy,
                          double* fx, double* fy) {
  *fx = -s.kx * (x - s.anchor[0]) - s.cx * vx;
  *fy = -s.ky * (y - s.anchor[1]) - s.cy * vy;
}

// The support pool: every SupportSpring's force on its element.
inline void add_support_forces(const Model& m, const ForceFrame& fr, Eigen::VectorXd& f) {
  for (const SupportSpring& s : m.supports) {
    const Kinematics k = kinematics(m, s.element, fr.q, fr.v);
    double fx = 0.0, fy = 0.0;
    support_force(s, k.x, k.y, k.vx, k.vy, &fx, &fy);
    add_force(m, s.element, fx, fy, f);
  }
}

inline double support_energy(const SupportSpring& s, double x, double y) {
  const double dx = x - s.anchor[0], dy = y - s.anchor[1];
  return 0.5 * (s.kx * dx * dx + s.ky * dy * dy);
}

}  // namespace rotordem::core
