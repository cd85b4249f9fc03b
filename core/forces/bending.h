// Bending spring-damper K_E-C_E between two shaft elements (paper eq. 27-29).
//
// F_a = -K_E (c_a - c_b) - C_E (v_a - v_b),   F_b = -F_a            [N]
// K_E [N/m], C_E [N s/m]; c, v element centres and velocities in the plane.
// Eq. (27) writes the spring along the line of centres with magnitude K_E D_ij: with zero rest
// length (the undeformed shaft is straight, all centres on the axis) that is the vector law
// above. Eq. (28) applies the damper only along the line of centres, which leaves a circular
// (forward-whirl) relative motion undamped; rotordem damps the full relative velocity, the
// law of the Jeffcott rotor m z'' + c z' + k z that the closed forms (docs/physics.md §4.1) use.
#pragma once

#include <Eigen/Core>

#include "core/forces/force_frame.h"
#include "core/model/model.h"

namespace rotordem::core {

inline void bending_force(const BendingLink& l, double dx, double dy, double dvx, double dvy,
                          double* fx, double* fy) {
  *fx = -l.k * dx - l.c * dvx;  // on a; (dx, dy) = c_a - c_b
  *fy = -l.k * dy - l.c * dvy;
}

// The bending-link pool: equal and opposite forces on both ends of every link.
inline void add_bending_forces(const Model& m, const ForceFrame& fr, Eigen::VectorXd& f) {
  for (const BendingLink& l : m.bending) {
    const Kinematics a = kinematics(m, l.a, fr.q, fr.v);
    const Kinematics b = kinematics(m, l.b, fr.q, fr.v);
    double fx = 0.0, fy = 0.0;
    bending_force(l, a.x - b.x, a.y - b.y, a.vx - b.vx, a.vy - b.vy, &fx, &fy);
    add_force(m, l.a, fx, fy, f);
    add_force(m, l.b, -fx, -fy, f);
  }
}

inline double bending_energy(const BendingLink& l, double dx, double dy) {
  return 0.5 * l.k * (dx * dx + dy * dy);
}

}  // namespace rotordem::core
