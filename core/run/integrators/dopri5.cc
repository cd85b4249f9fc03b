// Dormand-Prince 5(4): see dopri5.h for the method, the error norm and the contact handling.
#include "core/run/integrators/dopri5.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/forces/dynamics.h"
#include "core/forces/hertz_contact.h"
#include "core/run/integrators/integrator.h"
#include "core/run/stability.h"

namespace rotordem::core {

namespace {

constexpr int kStages = 7;
// Nodes c_i and the Butcher matrix a_ij (row 6 = the 5th-order weights b_j: FSAL).
constexpr double kC[kStages] = {0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0};
constexpr double kA[kStages][kStages - 1] = {
    {0, 0, 0, 0, 0, 0},
    {0.2, 0, 0, 0, 0, 0},
    {3.0 / 40.0, 9.0 / 40.0, 0, 0, 0, 0},
    {44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0, 0, 0},
    {19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0, 0},
    {9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0},
    {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0}};
// Error weights e_i = b_i - b*_i (5th minus embedded 4th order).
constexpr double kE[kStages] = {71.0 / 57600.0,       0.0,           -71.0 / 16695.0,
                                71.0 / 1920.0,        -17253.0 / 339200.0, 22.0 / 525.0,
                                -1.0 / 40.0};
// Shampine's continuous extension (Hairer's contd5 coefficients d_i).
constexpr double kD[kStages] = {-12715105075.0 / 11282082432.0, 0.0,
                                87487479700.0 / 32700410799.0, -10690763975.0 / 1880347072.0,
                                701980252875.0 / 199316789632.0, -1453857185.0 / 822651844.0,
                                69997945.0 / 29380423.0};
// Largest contact gap, as a fraction of the disk radius, taken as the error length scale.
constexpr double kMaxGapOfRadius = 1e-2;
// Bisection steps locating a contact event on the dense output (2^-40 of the step).
constexpr int kEventBisections = 40;

// Stage i at (t, q, v): tangential histories F_t,n + h sum_j a_ij r_j, forces, derivatives.
void stage(const Model& m, const State& s, Workspace& ws, int i, double t, const Eigen::VectorXd& q,
           const Eigen::VectorXd& v, double h) {
  detail::stage_histories(m, s, ws, kA[i], i, h);
  evaluate_forces(m, t, q, v, ws.stage_hist, 0.0, ws, ws.force);
  ws.stage_q[i] = v;
  accelerations(m, ws.force, ws.stage_v[i]);
  for (std::size_t c = 0; c < m.contacts.size(); ++c) {
    ws.stage_slip[i][c] = ws.contact_eval[c].spring_rate;
    ws.stage_contact[i][c] = ws.contact_eval[c];
  }
}

// Position of DOF d on the dense output of the last trial at theta (scalar: event location).
double dense_position(const Workspace& ws, double theta, int d) {
  const double t1 = 1.0 - theta;
  const double diff = ws.q_trial[d] - ws.q_start[d];
  return ws.q_start[d] +
         theta * (diff + t1 * (ws.dense_q[0][d] +
                               theta * (ws.dense_q[1][d] + t1 * ws.dense_q[2][d])));
}

void prepare_dense(Workspace& ws, double h) {
  if (ws.dense_ready) return;
  // rcont3 = h k1 - (y1 - y0), rcont4 = (y1 - y0) - h k7 - rcont3, rcont5 = h sum d_i k_i.
  ws.dense_q[0] = h * ws.stage_q[0] - (ws.q_trial - ws.q_start);
  ws.dense_v[0] = h * ws.stage_v[0] - (ws.v_trial - ws.v_start);
  ws.dense_q[1] = (ws.q_trial - ws.q_start) - h * ws.stage_q[6] - ws.dense_q[0];
  ws.dense_v[1] = (ws.v_trial - ws.v_start) - h * ws.stage_v[6] - ws.dense_v[0];
  ws.dense_q[2] = (h * kD[0]) * ws.stage_q[0];
  ws.dense_v[2] = (h * kD[0]) * ws.stage_v[0];
  for (int i = 2; i < kStages; ++i) {
    ws.dense_q[2] += (h * kD[i]) * ws.stage_q[i];
    ws.dense_v[2] += (h * kD[i]) * ws.stage_v[i];
  }
  ws.dense_ready = true;
}

// Penetration of pair c at the dense-output state theta of the last trial [m].
double dense_penetration(const Model& m, const Workspace& ws, const ContactPair& c, double theta) {
  double p[2][2];
  const int ends[2] = {c.inner, c.outer};
  for (int k = 0; k < 2; ++k) {
    const int d = m.dof[ends[k]];
    for (int j = 0; j < 2; ++j) {
      p[k][j] = d >= 0 ? dense_position(ws, theta, d + j) : m.rest_position[ends[k]][j];
    }
  }
  return std::hypot(p[0][0] - p[1][0], p[0][1] - p[1][1]) - c.gap;
}

}  // namespace

double approach_speed(const Model& m, const ContactPair& c, const Eigen::VectorXd& q,
                      const Eigen::VectorXd& v) {
  double p[2][2], w[2][2];
  const int ends[2] = {c.inner, c.outer};
  for (int k = 0; k < 2; ++k) {
    const int d = m.dof[ends[k]];
    for (int j = 0; j < 2; ++j) {
      p[k][j] = d >= 0 ? q[d + j] : m.rest_position[ends[k]][j];
      w[k][j] = d >= 0 ? v[d + j] : 0.0;
    }
  }
  const double dx = p[0][0] - p[1][0], dy = p[0][1] - p[1][1];
  const double dist = std::hypot(dx, dy);
  return dist > 0.0 ? ((w[0][0] - w[1][0]) * dx + (w[0][1] - w[1][1]) * dy) / dist : 0.0;
}

double error_length_scale(const Model& m) {
  double scale = std::numeric_limits<double>::infinity();
  for (const Bearing& b : m.bearings) scale = std::min(scale, b.clearance);
  // A contact gap counts up to kMaxGapOfRadius of the disk radius: beyond it is open space
  // (a disk on a 1 km "floor" ring), not a clearance the motion is measured against.
  for (const ContactPair& c : m.contacts) {
    if (c.gap > 0.0) scale = std::min(scale, std::min(c.gap, kMaxGapOfRadius * c.r_inner));
  }
  if (std::isfinite(scale)) return scale;
  double r = std::numeric_limits<double>::infinity();
  for (double x : m.radius) {
    if (x > 0.0) r = std::min(r, x);
  }
  return std::isfinite(r) ? 1e-3 * r : 1e-3;
}

void set_error_weights(const Model& m, double tolerance, double length_scale, double omega_ref,
                       Workspace& ws) {
  ws.atol_length = tolerance * length_scale;
  for (int d = 0; d < m.num_dof; ++d) {
    const double unit = d < m.num_translational_dof ? length_scale : 1.0;
    ws.weight_q[d] = 1.0 / (tolerance * unit);
    ws.weight_v[d] = 1.0 / (tolerance * unit * omega_ref);
  }
}

double dopri5_trial(const Model& m, const State& s, Workspace& ws, double h) {
  ws.fault = StepFault::none;
  ws.dense_ready = false;
  ws.q_start = s.q;
  ws.v_start = s.v;
  if (ws.fsal_pending) {
    ws.stage_q[0].swap(ws.stage_q[kStages - 1]);
    ws.stage_v[0].swap(ws.stage_v[kStages - 1]);
    ws.stage_slip[0].swap(ws.stage_slip[kStages - 1]);
    ws.stage_contact[0].swap(ws.stage_contact[kStages - 1]);
    ws.fsal_pending = false;
    ws.fsal_valid = true;
  }
  if (!ws.fsal_valid) {
    stage(m, s, ws, 0, s.t, s.q, s.v, h);
    ws.fsal_valid = true;
  }
  for (int i = 1; i < kStages; ++i) {
    ws.q_stage = s.q;
    ws.v_stage = s.v;
    for (int j = 0; j < i; ++j) {
      if (kA[i][j] == 0.0) continue;
      ws.q_stage += (h * kA[i][j]) * ws.stage_q[j];
      ws.v_stage += (h * kA[i][j]) * ws.stage_v[j];
    }
    if (i == kStages - 1) {  // the 5th-order solution is the input of the FSAL stage
      ws.q_trial = ws.q_stage;
      ws.v_trial = ws.v_stage;
    }
    stage(m, s, ws, i, s.t + kC[i] * h, ws.q_stage, ws.v_stage, h);
  }
  // A penetration beyond its bound at an inner stage is not a fault of the motion (stage states
  // are extrapolations); the run loop checks the accepted step's end (dopri5_penetration_fault).
  if (ws.fault == StepFault::penetration) ws.fault = StepFault::none;
  if (ws.fault != StepFault::none || !std::isfinite(ws.q_trial.sum() + ws.v_trial.sum())) {
    ws.fault = StepFault::non_finite;
    return std::numeric_limits<double>::infinity();
  }
  ws.q_stage = kE[0] * ws.stage_q[0];
  ws.v_stage = kE[0] * ws.stage_v[0];
  for (int i = 2; i < kStages; ++i) {
    ws.q_stage += kE[i] * ws.stage_q[i];
    ws.v_stage += kE[i] * ws.stage_v[i];
  }
  double err = h * std::max(ws.q_stage.cwiseAbs().cwiseProduct(ws.weight_q).maxCoeff(),
                            ws.v_stage.cwiseAbs().cwiseProduct(ws.weight_v).maxCoeff());
  // A stuck tangential spring is a state too: its force error, as the spring's displacement,
  // counts like a position (an unresolved stick ringing otherwise pumps itself into slip).
  for (std::size_t c = 0; c < m.contacts.size(); ++c) {
    const ContactEval& a = ws.stage_contact[0][c];
    const ContactEval& b = ws.stage_contact[kStages - 1][c];
    if (!m.contacts[c].tangential_spring || a.phase != ContactPhase::stick ||
        b.phase != ContactPhase::stick) {
      continue;
    }
    double ef = 0.0;
    for (int i = 0; i < kStages; ++i) ef += kE[i] * ws.stage_slip[i][c];
    const double ks = tangential_stiffness(m.contacts[c], b.penetration);
    if (ks > 0.0) err = std::max(err, h * std::fabs(ef) / (ks * ws.atol_length));
  }
  return std::isfinite(err) ? err : std::numeric_limits<double>::infinity();
}

void dopri5_accept(const Model& m, State& s, Workspace& ws, double h) {
  for (std::size_t c = 0; c < m.contacts.size(); ++c) {
    const ContactEval& last = ws.stage_contact[kStages - 1][c];
    ContactHistory& hist = s.contacts[c];
    if (last.phase == ContactPhase::separated) {
      hist = ContactHistory{};
      continue;
    }
    // The FSAL stage saw exactly F_t,n + h sum b_i r_i, capped: its force is the commit.
    hist.tangential_force = last.tangential_force;
    hist.in_contact = true;
  }
  s.q = ws.q_trial;
  s.v = ws.v_trial;
  s.t += h;
  ++s.step;
  // FSAL: the last stage becomes the first one of the next step. The swap waits for the next
  // trial so that dense output of this step (which needs k7) stays available until then.
  ws.fsal_pending = true;
}

void dopri5_dense(Workspace& ws, double h, double theta, Eigen::VectorXd& q, Eigen::VectorXd& v) {
  prepare_dense(ws, h);
  const double t1 = 1.0 - theta;
  q = ws.q_start + theta * ((ws.q_trial - ws.q_start) +
                            t1 * (ws.dense_q[0] + theta * (ws.dense_q[1] + t1 * ws.dense_q[2])));
  v = ws.v_start + theta * ((ws.v_trial - ws.v_start) +
                            t1 * (ws.dense_v[0] + theta * (ws.dense_v[1] + t1 * ws.dense_v[2])));
}

int dopri5_contact_event(const Model& m, Workspace& ws, double h, double min_theta,
                         double* theta) {
  int found = -1;
  double best = 2.0;
  for (std::size_t c = 0; c < m.contacts.size(); ++c) {
    if (ws.stage_contact[0][c].penetration > 0.0) continue;  // only first contacts overshoot
    // Detector: some stage state penetrates.
    bool closed = false;
    for (int i = 1; i < kStages && !closed; ++i) closed = ws.stage_contact[i][c].penetration > 0.0;
    if (!closed) continue;
    const ContactPair& pair = m.contacts[c];
    // An overshoot only when this step would resolve the impact by too few steps: grazing
    // touches and the micro-bounces of a settling contact are left to the error control
    // (locating each of them would stall on a Zeno sequence).
    const double vn = std::max(approach_speed(m, pair, ws.q_start, ws.v_start),
                               approach_speed(m, pair, ws.q_trial, ws.v_trial));
    if (!(vn > 0.0) || h * kAdaptiveStepsPerImpact <= impact_duration(pair, vn)) continue;
    prepare_dense(ws, h);
    // First stage node where the dense output penetrates brackets the onset.
    double lo = 0.0, hi = -1.0;
    for (int i = 1; i < kStages; ++i) {
      if (dense_penetration(m, ws, pair, kC[i]) > 0.0) {
        hi = kC[i];
        break;
      }
      lo = std::max(lo, kC[i]);
    }
    if (hi < 0.0 || hi < lo) continue;  // a graze the dense output does not confirm
    for (int it = 0; it < kEventBisections; ++it) {
      const double mid = 0.5 * (lo + hi);
      (dense_penetration(m, ws, pair, mid) > 0.0 ? hi : lo) = mid;
    }
    if (lo < min_theta || lo >= best) continue;
    best = lo;
    found = static_cast<int>(c);
  }
  if (found >= 0) *theta = best;
  return found;
}

int dopri5_penetration_fault(const Model& m, const Workspace& ws) {
  for (std::size_t c = 0; c < m.contacts.size(); ++c) {
    if (ws.stage_contact[kStages - 1][c].penetration > m.contacts[c].max_penetration) {
      return static_cast<int>(c);
    }
  }
  return -1;
}

ContactStepSummary dopri5_contact_summary(const Workspace& ws, double h, int c) {
  ContactStepSummary out;
  // In contact when an accepted state (the step end) penetrates: the inner stages are
  // lower-order states, and counting their penetrations reported hundreds of impacts for an
  // orbit that never touches (issue 14). Onsets that matter are step ends (contact events).
  const bool at_start = ws.stage_contact[0][c].penetration > 0.0;
  const bool at_end = ws.stage_contact[kStages - 1][c].penetration > 0.0;
  out.in_contact = at_end;
  if (!at_start && !at_end) return out;
  for (int i = 0; i < kStages; ++i) {
    const ContactEval& ev = ws.stage_contact[i][c];
    if (ev.penetration <= 0.0) continue;
    if (i < kStages - 1) out.impulse += h * kA[kStages - 1][i] * ev.normal_force;
    // Peaks from the step ends only: the inner stage states are lower-order approximations.
    if (i != 0 && i != kStages - 1) continue;
    out.peak_force = std::max(out.peak_force, ev.normal_force);
    out.peak_penetration = std::max(out.peak_penetration, ev.penetration);
  }
  out.slipping = ws.stage_contact[kStages - 1][c].phase == ContactPhase::slip;
  return out;
}

double StepController::next(double h, double err, bool accepted) {
  constexpr double kBeta = 0.04;
  constexpr double kExponent = 0.2 - 0.75 * kBeta;
  constexpr double kSafety = 0.9;
  constexpr double kMaxShrink = 5.0;  // h_new >= h / 5
  constexpr double kMaxGrow = 0.1;    // h_new <= 10 h
  const double fac11 = std::isfinite(err) ? std::pow(err, kExponent) : 1e300;
  if (accepted) {
    double fac = fac11 / std::pow(err_old_, kBeta);
    fac = std::max(kMaxGrow, std::min(kMaxShrink, fac / kSafety));
    double h_new = h / fac;
    if (rejected_) h_new = std::min(h_new, h);
    err_old_ = std::max(err, 1e-4);
    rejected_ = false;
    return h_new;
  }
  rejected_ = true;
  return h / std::min(kMaxShrink, fac11 / kSafety);
}

}  // namespace rotordem::core
