// What every interaction pool reads during one force evaluation (core/forces/dynamics.cc):
// the instant, the state, the drive speed, and the helpers that gather an element's kinematics
// and scatter a force or moment into the generalized force f (layout of q, core/model/state.h).
//
// Each interaction kind is one module of core/forces/ with one pool in the Model (a contiguous
// array per kind, Box2D's contact arrays, MuJoCo's per-type arrays) and one function
// add_<kind>_forces(const Model&, const ForceFrame&, Workspace&, f) that loops over its pool.
// evaluate_forces() calls them in a fixed order; that order is the floating-point summation
// order of f, so results are reproducible bit for bit.
#pragma once

#include <Eigen/Core>

#include "core/model/model.h"

namespace rotordem::core {

struct ForceFrame {
  double t = 0.0;                  // [s]
  const Eigen::VectorXd& q;        // generalized positions
  const Eigen::VectorXd& v;        // generalized velocities
  double w_drive = 0.0;            // [rad/s] drive speed at t (0 without driven elements)

  // Spin rate of element e [rad/s]: the drive, its spin DOF, or zero.
  double rate(const Model& m, int e) const {
    switch (m.spin[e]) {
      case SpinMode::driven:
        return w_drive;
      case SpinMode::free:
        return v[m.spin_dof[e]];
      case SpinMode::none:
        break;
    }
    return 0.0;
  }
};

struct Kinematics {
  double x, y, vx, vy;  // [m], [m/s] centre of an element and its velocity
};

// Centre and velocity of element e (a fixed element sits at its rest position).
inline Kinematics kinematics(const Model& m, int e, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& v) {
  const int d = m.dof[e];
  if (d < 0) return {m.rest_position[e][0], m.rest_position[e][1], 0.0, 0.0};
  return {q[d], q[d + 1], v[d], v[d + 1]};
}

// f += (fx, fy) on element e's translational DOFs (nothing for a fixed element).
inline void add_force(const Model& m, int e, double fx, double fy, Eigen::VectorXd& f) {
  const int d = m.dof[e];
  if (d < 0) return;
  f[d] += fx;
  f[d + 1] += fy;
}

// A moment about z on element e: its spin DOF, or, for a driven element, the drive's reaction
// (Workspace::drive_torque).
inline void add_torque(const Model& m, int e, double torque, double& drive_torque,
                       Eigen::VectorXd& f) {
  if (m.spin_dof[e] >= 0) {
    f[m.spin_dof[e]] += torque;
  } else if (m.spin[e] == SpinMode::driven) {
    drive_torque -= torque;  // the drive holds the speed against this moment
  }
}

struct Workspace;  // core/model/workspace.h (which includes the force-law headers)

}  // namespace rotordem::core
