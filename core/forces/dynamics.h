// The generalized force of a compiled model: the sum of every force law of core/forces/
// (paper eq. 30-31), evaluated at one instant.
//
// Layout: f has the layout of q (see core/model/state.h). The sum is one stage per interaction
// pool (core/forces/force_frame.h): gravity, supports, bending links, shafts, torsion links,
// unbalances, contacts, oil films, in this order, which is the floating-point summation order. Driven spins take the drive profile from
// the Workspace; fixed elements sit at their rest position. Only the interactions that exist
// in the Model are visited; contact pairs whose gap is open exit before any square root.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/model/model.h"
#include "core/model/state.h"
#include "core/model/workspace.h"

namespace rotordem::core {

// f = F(t, q, v). Tangential springs start from `committed` and slip for `slip_dt` seconds at
// the slip speed of this evaluation; the resulting histories go to ws.trial_contacts.
// Per-interaction results go to ws.contact_eval and ws.film_eval; an out-of-bounds penetration
// sets ws.fault. Allocates nothing, throws nothing.
void evaluate_forces(const Model& m, double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                     const std::vector<ContactHistory>& committed, double slip_dt, Workspace& ws,
                     Eigen::VectorXd& f);

// a = M^-1 f: f.cwiseProduct(inv_inertia) (bit for bit the diagonal product), with the dense
// inverse mass of each reduced shaft block (core/model/shaft_modal_reduction.h) over its DOFs.
// a must not alias f; allocates nothing once a has the size of f.
void accelerations(const Model& m, const Eigen::VectorXd& f, Eigen::VectorXd& a);

// Contact-aware step control: after a step, a pair that was open at the step start
// (ws.closed_at_start, set by the integrator) and now penetrates is a new impact; if at its
// approach speed it would last fewer than kStepsPerImpact steps, sets ws.refine = impact
// (the run loop rejects the step and retakes it with a smaller dt).
bool check_impacts(const Model& m, const State& s, Workspace& ws);

// Spin angle, rate and acceleration of element e at time t (driven: the drive; free: q, v and
// the last evaluated acceleration; none: zero).
double spin_angle(const Model& m, const Workspace& ws, int e, double t, const Eigen::VectorXd& q);
double spin_rate(const Model& m, const Workspace& ws, int e, double t, const Eigen::VectorXd& v);

// Total mechanical energy: kinetic + elastic (links, supports, shafts, torsion, contacts) +
// gravity [J]. Oil film and dampers dissipate; unbalance and drive inject.
double mechanical_energy(const Model& m, const Workspace& ws, double t, const Eigen::VectorXd& q,
                         const Eigen::VectorXd& v);

}  // namespace rotordem::core
