#include "core/model/workspace.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rotordem::core {

namespace {
constexpr int kMaxStages = 7;  // Dormand-Prince 5(4) with FSAL
}  // namespace

Workspace::Workspace(const Model& m) {
  const int n = m.num_dof;
  force = Eigen::VectorXd::Zero(n);
  acc = Eigen::VectorXd::Zero(n);
  q_stage = Eigen::VectorXd::Zero(n);
  v_stage = Eigen::VectorXd::Zero(n);
  stage_q.assign(kMaxStages, Eigen::VectorXd::Zero(n));
  stage_v.assign(kMaxStages, Eigen::VectorXd::Zero(n));
  trial_contacts.assign(m.contacts.size(), ContactHistory{});
  contact_eval.assign(m.contacts.size(), ContactEval{});
  film_eval.assign(m.bearings.size(), FilmEval{});
  spin_accel.assign(m.num_elements, 0.0);
  int scratch = 0;
  for (const ShaftOperator& s : m.shafts) scratch = std::max(scratch, s.beam.scratch_size());
  shaft_w.assign(m.max_shaft_nodes, 0.0);
  shaft_f.assign(m.max_shaft_nodes, 0.0);
  shaft_scratch.assign(scratch, 0.0);
  int block = 0;
  for (const ReducedBlock& b : m.reduced_blocks) block = std::max(block, b.size);
  reduced_q.assign(block, 0.0);
  reduced_v.assign(block, 0.0);
  stage_slip.assign(kMaxStages, std::vector<double>(m.contacts.size(), 0.0));
  closed_at_start.assign(m.contacts.size(), 0);
  for (Eigen::VectorXd* x : {&q_start, &v_start, &q_trial, &v_trial, &event_q, &event_v}) {
    *x = Eigen::VectorXd::Zero(n);
  }
  weight_q = Eigen::VectorXd::Ones(n);
  weight_v = Eigen::VectorXd::Ones(n);
  for (int i = 0; i < 3; ++i) {
    dense_q[i] = Eigen::VectorXd::Zero(n);
    dense_v[i] = Eigen::VectorXd::Zero(n);
  }
  stage_hist.assign(m.contacts.size(), ContactHistory{});
  stage_contact.assign(kMaxStages, std::vector<ContactEval>(m.contacts.size()));
  film_eccentricity_bound.assign(m.bearings.size(), std::numeric_limits<double>::infinity());
  penetration_bound.assign(m.contacts.size(), std::numeric_limits<double>::infinity());
}

void Workspace::set_step(double step_dt) {
  dt = step_dt;
  const double w = drive.omega_run;
  rot_step_c = std::cos(w * dt);
  rot_step_s = std::sin(w * dt);
  rot_half_c = std::cos(0.5 * w * dt);
  rot_half_s = std::sin(0.5 * w * dt);
  trig_t = -1.0;
  trig_steps_since_sync = 0;
}

}  // namespace rotordem::core
