// Elastic and damping force of a continuous shaft compiled to a beam operator (paper §3,
// docs/physics.md §3): per direction x, y, f_w = K w + beta K wdot over the shaft's nodal
// deflections w [m] (K from the three-moment operator of core/model/shaft_beam.h, applied without
// forming the matrix; beta [s] stiffness-proportional damping). A fixed node enters with its rest
// position and no velocity.
#pragma once

#include <Eigen/Core>

#include "core/forces/force_frame.h"
#include "core/model/model.h"

namespace rotordem::core {

// The shaft pool: every ShaftOperator's nodal forces, x then y. Uses the workspace's shaft
// scratch (sized by Model::max_shaft_nodes). Defined in shaft.cc.
void add_shaft_forces(const Model& m, const ForceFrame& fr, Workspace& ws, Eigen::VectorXd& f);

// The reduced shaft pool (a model from core/model/shaft_modal_reduction.h): per ReducedBlock and
// direction f_r -= K_r r + C_r r' (torsion: angles and rates relative to the drive, or to the
// block's first coordinate, and the drive's angular acceleration through T^T M t_d); the moment
// the shaft applies to the driven elements goes to ws.drive_torque as the links' would.
// Nothing for a model that is not reduced. Uses ws.reduced_q / reduced_v.
void add_reduced_shaft_forces(const Model& m, const ForceFrame& fr, Workspace& ws,
                              Eigen::VectorXd& f);

// Relative coordinates of block b in direction dir into rq, rv (size b.size): the lateral
// coordinates as they are; torsion minus the reference angle and rate on the boundary rows.
void reduced_coordinates(const ReducedBlock& b, int dir, double t, const Eigen::VectorXd& q,
                         const Eigen::VectorXd& v, const Workspace& ws, double* rq, double* rv);

}  // namespace rotordem::core
