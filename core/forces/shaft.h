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

}  // namespace rotordem::core
