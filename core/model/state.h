// State: the small, restartable part of a simulation (positions, velocities, contact history).
//
// Layout of the generalized coordinates q (and rates v), fixed by compile():
//   q[Model::dof[e]], q[Model::dof[e] + 1]  centre x, y of translating element e   [m]
//   q[Model::spin_dof[e]]                    spin angle of free-spin element e     [rad]
// Driven spins are kinematic (Workspace::drive) and fixed elements have no DOF.
//
// Velocity convention: `v` is the velocity at time `t` (for the leapfrog family it is the
// second-order predicted velocity v(t-dt/2) + dt/2 a(t-dt), see core/run/integrators/). `v_half`
// holds v(t - dt/2) for the leapfrog family and is empty for Runge-Kutta methods.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace rotordem::core {

// History of one contact pair (rub-impact or bearing metal contact).
struct ContactHistory {
  double tangential_force = 0.0;  // [N] elastic tangential spring force on the inner element,
                                  // along t = z x n (n from the outer centre to the inner one)
  bool in_contact = false;
};

struct State {
  double t = 0.0;          // [s]
  std::int64_t step = 0;   // steps taken since t = 0
  Eigen::VectorXd q;       // generalized coordinates (see layout above)
  Eigen::VectorXd v;       // generalized velocities at t
  Eigen::VectorXd v_half;  // leapfrog family: v(t - dt/2); empty otherwise
  std::vector<ContactHistory> contacts;  // one per Model contact pair
};

}  // namespace rotordem::core
