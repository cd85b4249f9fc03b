// Rub-impact contact between a disk and the ring around it (paper §2.2.2 and §2.3.1.1).
//
// A disk `i` (outer radius r_i) inside a ring `o` (bore radius r_o), centres c_i, c_o:
//   D = |c_i - c_o|,  n = (c_i - c_o)/D (from the ring centre to the disk centre),  t = z x n
//   S = D + r_i - r_o                       penetration, eq. (19); contact iff S > 0, eq. (17)
// Normal force on the disk is -F_n n, F_n = F_e + F_d with
//   Hertz  F_e = 4/3 E* sqrt(R*) S^{3/2}    eq. (1)/(18);  1/E* = (1-v_i^2)/E_i + (1-v_o^2)/E_o
//          R* of internal (conformal) contact: 1/R* = 1/r_i - 1/r_o. (Eq. (1) prints
//          r1 r2/(r1 + r2), the external-contact form; a disk touching the inside of its ring
//          has curvatures of opposite sign.) R* can be overridden per contact.
//   linear F_e = k_r S                      (classic rub literature, e.g. Chu & Zhang 1998)
//   F_d = C dS/dt, zeta = -ln(xi)/sqrt(pi^2 + ln^2 xi) from the restitution xi:
//     tsuji  C = 2 sqrt(5/6) zeta sqrt(m* S_n),  S_n = dF_e/dS = 3/2 k_h S^{1/2}
//            (Tsuji et al. 1992 / LIGGGHTS; gives the input restitution exactly, e.g. 0.5000)
//     paper  C_n = 2 zeta sqrt(K_n m*), K_n = F_e/S  eq. (2), (6), recomputed every step
//            (with a Hertz spring it returns e = 0.5396 for xi = 0.5, 0.1413 for 0.1, 0.9101 for
//            0.9: the linear-oscillator formula does not fit a S^{3/2} spring)
//     linear law: C = 2 zeta sqrt(k_r m*) (exact for a linear spring-dashpot)
//   m* = m_i m_o/(m_i + m_o) (a fixed element counts as infinitely heavy).
//   The normal force is not clamped at zero: the contact ends when S returns to 0, which is
//   what makes the restitution exact (clamping F_n >= 0 would raise e = 0.5 to 0.55).
// Tangential force on the disk is F_t t, an incremental spring capped by Coulomb's slider:
//   v_t = (v_i - v_o).t + w_i r_i - w_o r_o   slip speed incl. both spins, eq. (14) for an
//                                             internal contact (eq. 14 prints external: +w_o r_o)
//   K_s = 8 G* sqrt(R* S), 1/G* = (2 - v_i)/G_i + (2 - v_o)/G_o      eq. (3)-(4)
//   F_t <- F_t - K_s v_t dt                   eq. (5), (22)-(23); C_s = 0, eq. (7)
//   |F_t| > mu |F_n|  =>  F_t = mu |F_n| F_t/|F_t|  (slip)             eq. (24)-(26)
//   The cap acts on the tangential force vector; in this planar model (no axial motion) the
//   tangent space is the line t, so the vector cap is the signed cap above. The history is
//   cleared on separation. With tangential_spring = false the force is pure sliding,
//   F_t = -mu |F_n| sign(v_t).
// Moments about z (eq. 31): disk r_i F_t, ring -r_o F_t.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "core/forces/force_frame.h"

#include "core/model/model.h"
#include "core/run/run.h"
#include "core/model/state.h"

namespace rotordem::core {

struct ContactEval {
  double fx = 0.0, fy = 0.0;      // [N] force on the inner element (outer gets the opposite)
  double torque_inner = 0.0;      // [N m]
  double torque_outer = 0.0;      // [N m]
  double normal_force = 0.0;      // [N] F_n (positive pushing apart)
  double tangential_force = 0.0;  // [N] F_t along t
  double penetration = 0.0;       // [m] S (<= 0: separated)
  double spring_rate = 0.0;       // [N/s] -K_s v_t, rate of the tangential spring force
  double friction_cap = 0.0;      // [N] mu |F_n|
  ContactPhase phase = ContactPhase::separated;
};

// Coulomb cap of eq. (24)-(26) on a tangential spring force.
inline double coulomb_cap(double f_t, double cap, ContactPhase* phase) {
  if (std::fabs(f_t) > cap) {
    *phase = ContactPhase::slip;
    return std::copysign(cap, f_t);
  }
  *phase = ContactPhase::stick;
  return f_t;
}

// Elastic normal force and its tangent stiffness dF_e/dS for penetration s > 0.
inline void normal_spring(const ContactPair& c, double s, double* force, double* stiffness) {
  switch (c.law) {
    case NormalLaw::linear:
      *force = c.linear_k * s;
      *stiffness = c.linear_k;
      return;
    case NormalLaw::hertz: {
      const double root = std::sqrt(s);
      *force = c.hertz_k * s * root;
      *stiffness = 1.5 * c.hertz_k * root;
      return;
    }
  }
}

// Normal dashpot coefficient C [N s/m] at penetration s > 0 (see the header comment).
inline double normal_damping(const ContactPair& c, double s) {
  if (c.zeta == 0.0) return 0.0;
  switch (c.law) {
    case NormalLaw::linear:
      return 2.0 * c.zeta * std::sqrt(c.linear_k * c.effective_mass);
    case NormalLaw::hertz:
      break;
  }
  const double root = std::sqrt(s);
  switch (c.damping) {
    case ContactDamping::tsuji: {
      constexpr double kSqrtFiveSixths = 0.91287092917527690;  // sqrt(5/6)
      return 2.0 * kSqrtFiveSixths * c.zeta * std::sqrt(c.effective_mass * 1.5 * c.hertz_k * root);
    }
    case ContactDamping::paper:  // K_n = F/S
      return 2.0 * c.zeta * std::sqrt(c.hertz_k * root * c.effective_mass);
  }
  return 0.0;  // unreachable: every damping model returns above
}

// Tangential spring stiffness K_s [N/m] at penetration s > 0.
inline double tangential_stiffness(const ContactPair& c, double s) {
  switch (c.law) {
    case NormalLaw::linear:
      return c.linear_ks;
    case NormalLaw::hertz:
      return c.shear_factor * std::sqrt(c.effective_radius * s);
  }
  return 0.0;  // unreachable: every law returns above
}

// Evaluates one contact pair. d = c_i - c_o and dv = v_i - v_o (centre position and velocity
// differences), surface_speed = w_i r_i - w_o r_o. The tangential spring advances from
// `committed` by the slip over `slip_dt` seconds; the result goes to `*trial`.
// Returns true when in contact. Allocation- and exception-free.
inline bool evaluate_contact(const ContactPair& c, double dx, double dy, double dvx, double dvy,
                             double surface_speed, const ContactHistory& committed,
                             double slip_dt, ContactHistory* trial, ContactEval* out) {
  const double d2 = dx * dx + dy * dy;
  // Cheap exit without a square root: S > 0 <=> D > r_o - r_i = gap >= 0.
  if (d2 <= c.gap * c.gap) {
    *trial = ContactHistory{};
    *out = ContactEval{};
    out->penetration = std::sqrt(d2) - c.gap;
    return false;
  }
  const double dist = std::sqrt(d2);
  const double s = dist - c.gap;
  const double nx = dx / dist, ny = dy / dist;
  const double tx = -ny, ty = nx;
  const double s_dot = dvx * nx + dvy * ny;
  const double v_t = dvx * tx + dvy * ty + surface_speed;

  double f_e = 0.0, s_n = 0.0;
  normal_spring(c, s, &f_e, &s_n);
  const double f_n = f_e + normal_damping(c, s) * s_dot;
  const double cap = c.mu * std::fabs(f_n);

  double f_t = 0.0;
  double rate = 0.0;
  ContactPhase phase = ContactPhase::stick;
  if (c.tangential_spring) {
    rate = -tangential_stiffness(c, s) * v_t;
    f_t = coulomb_cap(committed.tangential_force + rate * slip_dt, cap, &phase);
  } else {
    f_t = v_t > 0.0 ? -cap : (v_t < 0.0 ? cap : 0.0);
    phase = v_t != 0.0 ? ContactPhase::slip : ContactPhase::stick;
  }

  trial->tangential_force = f_t;
  trial->in_contact = true;
  out->fx = -f_n * nx + f_t * tx;
  out->fy = -f_n * ny + f_t * ty;
  out->torque_inner = c.r_inner * f_t;
  out->torque_outer = -c.r_outer * f_t;
  out->normal_force = f_n;
  out->tangential_force = f_t;
  out->penetration = s;
  out->spring_rate = rate;
  out->friction_cap = cap;
  out->phase = phase;
  return true;
}

// Elastic energy stored in the normal spring at penetration s [J].
inline double contact_energy(const ContactPair& c, double s) {
  if (s <= 0.0) return 0.0;
  switch (c.law) {
    case NormalLaw::linear:
      return 0.5 * c.linear_k * s * s;
    case NormalLaw::hertz:
      return 0.4 * c.hertz_k * s * s * std::sqrt(s);
  }
  return 0.0;  // unreachable: every law returns above
}

// The contact pool: every pair's normal and tangential force and its moments; the trial
// tangential histories go to ws.trial_contacts, the per-pair results to ws.contact_eval. A pair
// beyond its resolution bound asks for a refined step (ws.refine), beyond max_penetration the
// step faults (ws.fault). Defined in hertz_contact.cc.
void add_contact_forces(const Model& m, const ForceFrame& fr,
                        const std::vector<ContactHistory>& committed, double slip_dt,
                        Workspace& ws, Eigen::VectorXd& f);

}  // namespace rotordem::core
