// Rub-impact contacts (core/forces/hertz_contact.h): the compile step of a contact law and of
// the scene's rub pairs.
#include "core/forces/hertz_contact.h"

#include "core/model/compile_context.h"
#include "core/model/workspace.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rotordem::core::detail {

namespace {

constexpr double kPi = std::numbers::pi;
// Penetration beyond this fraction of the inner radius is outside Hertz's small-strain theory
// by two orders of magnitude: the run is declared diverged rather than continued.
constexpr double kMaxPenetrationOfRadius = 0.01;
// ... or beyond this fraction of the radial gap (a rotor half way into its case).
constexpr double kMaxPenetrationOfGap = 0.5;

}  // namespace

// Compiles one rub-impact pair with radii r_inner/r_outer (elements', or a bearing's). `p` points at its law (material and damping errors),
// `pair` at the pair itself (geometric errors: sizes, fixed ends, initial interference).
bool CompileContext::compile_contact(int inner, int outer, double r_inner, double r_outer,
                     const ContactLawDesc& law, const std::string& p, const std::string& pair,
                     ContactPair* out) {
  const ElementDesc& ei = elements[inner];
  const ElementDesc& eo = elements[outer];
  bool ok = true;
  if (!(law.restitution > 0.0 && law.restitution <= 1.0)) {
    error(p + "/restitution", "restitution must be in (0, 1], got " + fmt(law.restitution));
    ok = false;
  }
  bool needs_radius = false;  // a law whose stiffness depends on the effective radius R*
  switch (law.law) {
    case NormalLaw::linear:
      ok &= finite_positive(law.linear_stiffness, p + "/linear_stiffness",
                            "linear_stiffness (required by the linear law)");
      break;
    case NormalLaw::hertz:
      needs_radius = true;
      break;
  }
  if (!std::isfinite(law.friction)) {
    error(p + "/friction", "friction must be finite");
    ok = false;
  }
  if (law.effective_radius != 0.0) {
    ok &= finite_positive(law.effective_radius, p + "/effective_radius", "effective_radius");
  }
  const double gap = r_outer - r_inner;
  if (gap < 0.0) {
    error(pair, "the disk (radius " + fmt(r_inner) + " m) is larger than the ring bore (" +
                 fmt(r_outer) + " m)");
    ok = false;
  } else if (gap == 0.0 && law.effective_radius == 0.0 && needs_radius) {
    error(p + "/effective_radius",
          "disk radius equals the ring bore: conformal R* is infinite, give effective_radius");
    ok = false;
  }
  if (!moving(inner) && !moving(outer)) {
    error(pair, "both elements of the contact are fixed");
    ok = false;
  }
  if (!ok) return false;
  ContactPair& c = *out;
  c.inner = inner;
  c.outer = outer;
  c.name = ei.name + ":" + eo.name;
  c.law = law.law;
  c.damping = law.damping;
  c.r_inner = r_inner;
  c.r_outer = r_outer;
  c.gap = gap;
  c.effective_radius =
      law.effective_radius > 0.0 ? law.effective_radius : r_inner * r_outer / gap;
  c.effective_modulus = 1.0 / ((1.0 - ei.poisson_ratio * ei.poisson_ratio) / ei.youngs_modulus +
                               (1.0 - eo.poisson_ratio * eo.poisson_ratio) / eo.youngs_modulus);
  const double g_i = ei.youngs_modulus / (2.0 * (1.0 + ei.poisson_ratio));
  const double g_o = eo.youngs_modulus / (2.0 * (1.0 + eo.poisson_ratio));
  const double g_star = 1.0 / ((2.0 - ei.poisson_ratio) / g_i + (2.0 - eo.poisson_ratio) / g_o);
  c.hertz_k = 4.0 / 3.0 * c.effective_modulus * std::sqrt(c.effective_radius);
  c.shear_factor = 8.0 * g_star;
  c.linear_k = law.linear_stiffness;
  // Tangential/normal stiffness ratio of Hertz-Mindlin, K_s/S_n = 4 G*/E*.
  c.linear_ks = 4.0 * g_star / c.effective_modulus * law.linear_stiffness;
  // Bodies, not elements, collide: a disk rigidly linked to a rotor brings the rotor's mass.
  const double mi = body_mass_of(inner), mo = body_mass_of(outer);
  if (moving(inner) && moving(outer)) {
    c.effective_mass = mi * mo / (mi + mo);
  } else {
    c.effective_mass = moving(inner) ? mi : mo;
  }
  c.restitution = law.restitution;
  const double ln_e = std::log(law.restitution);
  c.zeta = -ln_e / std::sqrt(kPi * kPi + ln_e * ln_e);
  c.mu = law.friction >= 0.0 ? law.friction : std::min(ei.friction, eo.friction);
  c.tangential_spring = law.tangential_spring;
  c.max_penetration = kMaxPenetrationOfRadius * r_inner;
  if (gap > 0.0) c.max_penetration = std::min(c.max_penetration, kMaxPenetrationOfGap * gap);
  // Initial interference.
  const double dx = ei.initial_position[0] - eo.initial_position[0];
  const double dy = ei.initial_position[1] - eo.initial_position[1];
  const double s = std::hypot(dx, dy) - gap;
  if (s > c.max_penetration) {
    error(pair, "the disk starts " + fmt(s) + " m deep in the ring (bound " +
                 fmt(c.max_penetration) + " m): move its initial_position");
    return false;
  }
  if (s > 0.0) warning(p, "the disk starts in contact with the ring (penetration " + fmt(s) + " m)");
  return true;
}


void CompileContext::compile_contacts() {
  Model& m = *model;
  for (std::size_t i = 0; i < scene.contacts.size(); ++i) {
    const ContactDesc& cd = scene.contacts[i];
    const std::string p = ptr("/contacts", i);
    const int in = lookup(cd.inner, p + "/inner"), out = lookup(cd.outer, p + "/outer");
    if (in < 0 || out < 0) continue;
    if (in == out) {
      error(p + "/outer", "a contact needs two different elements");
      continue;
    }
    bool shapes = true;
    if (elements[in].shape != ElementShape::disk) {
      error(p + "/inner", "the inner element \"" + cd.inner + "\" must be a disk");
      shapes = false;
    }
    if (elements[out].shape != ElementShape::ring) {
      error(p + "/outer", "the outer element \"" + cd.outer + "\" must be a ring");
      shapes = false;
    }
    if (!shapes) continue;
    if (!pairs.insert({in, out}).second) {
      error(p, "duplicate contact " + cd.inner + ":" + cd.outer);
      continue;
    }
    ContactPair c;
    if (compile_contact(in, out, elements[in].radius, elements[out].radius, cd.law, p + "/law", p, &c)) {
      m.contacts.push_back(c);
    }
  }
}

}  // namespace rotordem::core::detail

namespace rotordem::core {

void add_contact_forces(const Model& m, const ForceFrame& fr,
                        const std::vector<ContactHistory>& committed, double slip_dt,
                        Workspace& ws, Eigen::VectorXd& f) {
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    const ContactPair& c = m.contacts[i];
    const Kinematics in = kinematics(m, c.inner, fr.q, fr.v);
    const Kinematics out = kinematics(m, c.outer, fr.q, fr.v);
    ContactEval& ev = ws.contact_eval[i];
    const double surface = fr.rate(m, c.inner) * c.r_inner - fr.rate(m, c.outer) * c.r_outer;
    if (!evaluate_contact(c, in.x - out.x, in.y - out.y, in.vx - out.vx, in.vy - out.vy, surface,
                          committed[i], slip_dt, &ws.trial_contacts[i], &ev)) {
      continue;
    }
    add_force(m, c.inner, ev.fx, ev.fy, f);
    add_force(m, c.outer, -ev.fx, -ev.fy, f);
    add_torque(m, c.inner, ev.torque_inner, ws.drive_torque, f);
    add_torque(m, c.outer, ev.torque_outer, ws.drive_torque, f);
    if (ev.penetration > ws.penetration_bound[i] && ws.refine == RefineReason::none) {
      ws.refine = RefineReason::penetration;
      ws.refine_index = static_cast<int>(i);
      ws.refine_value = ev.penetration;
    }
    if (ev.penetration > c.max_penetration && ws.fault == StepFault::none) {
      ws.fault = StepFault::penetration;
      ws.fault_element = c.inner;
      ws.fault_contact = static_cast<int>(i);
    }
  }
}

}  // namespace rotordem::core
