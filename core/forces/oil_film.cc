// Oil-film bearings (core/forces/oil_film.h): their compile step (the film and its metal
// contact, compiled by compile_contact()).
#include "core/forces/oil_film.h"

#include "core/model/compile_context.h"
#include "core/model/workspace.h"

#include <cmath>
#include <numbers>

namespace rotordem::core::detail {

namespace {

constexpr double kPi = std::numbers::pi;
// Journal radius and D/2 of its bearing are "the same" within this relative difference.
constexpr double kRadiusMatchTolerance = 1e-3;

}  // namespace

void CompileContext::compile_bearings() {
  Model& m = *model;
  for (std::size_t i = 0; i < scene.bearings.size(); ++i) {
    const BearingDesc& bd = scene.bearings[i];
    const std::string p = ptr("/bearings", i);
    const int j = lookup(bd.journal, p + "/journal"), h = lookup(bd.housing, p + "/housing");
    bool ok = finite_positive(bd.length, p + "/length", "length");
    ok &= finite_positive(bd.diameter, p + "/diameter", "diameter");
    ok &= finite_positive(bd.clearance, p + "/clearance", "clearance");
    ok &= finite_positive(bd.viscosity, p + "/viscosity", "viscosity");
    ok &= finite_nonnegative(bd.supply_pressure, p + "/supply_pressure", "supply_pressure");
    if (!(bd.max_film_eccentricity > 0.0 && bd.max_film_eccentricity < 1.0)) {
      error(p + "/max_film_eccentricity",
            "max_film_eccentricity must be in (0, 1), got " + fmt(bd.max_film_eccentricity));
      ok = false;
    }
    if (j < 0 || h < 0 || !ok) continue;
    if (j == h) {
      error(p + "/housing", "journal and housing must be different elements");
      continue;
    }
    if (elements[j].shape != ElementShape::disk) {
      error(p + "/journal", "the journal \"" + bd.journal + "\" must be a disk");
      continue;
    }
    if (pairs.count({j, h})) {
      error(p, "a bearing already models the contact of " + bd.journal + " in " + bd.housing +
                   "; remove the duplicate entry in /contacts");
      continue;
    }
    pairs.insert({j, h});
    const double r = 0.5 * bd.diameter;
    if (bd.clearance >= 0.1 * r) {
      error(p + "/clearance", "clearance " + fmt(bd.clearance) +
                                  " m is not small against the journal radius " + fmt(r) + " m");
      continue;
    }
    if (std::fabs(elements[j].radius - r) > kRadiusMatchTolerance * r) {
      warning(p + "/diameter", "journal radius " + fmt(elements[j].radius) +
                                   " m differs from diameter/2 = " + fmt(r) +
                                   " m; the bearing uses diameter/2");
    }
    const FilmSlenderness range = film_slenderness(bd.model);
    if (bd.length / bd.diameter > range.max_ratio) {
      warning(p + "/length", "L/D = " + fmt(bd.length / bd.diameter) + " > " +
                                 fmt(range.max_ratio) + ": " + range.above);
    } else if (bd.length / bd.diameter < range.min_ratio) {
      warning(p + "/length", "L/D = " + fmt(bd.length / bd.diameter) + " < " +
                                 fmt(range.min_ratio) + ": " + range.below);
    }
    if (elements[j].spin == SpinMode::none && elements[h].spin == SpinMode::none) {
      warning(p, "neither journal nor housing spins: the film only acts as a squeeze film");
    }
    const double ex = elements[j].initial_position[0] - elements[h].initial_position[0];
    const double ey = elements[j].initial_position[1] - elements[h].initial_position[1];
    if (std::hypot(ex, ey) >= bd.clearance) {
      error(p, "the journal starts outside the clearance circle (eccentricity " +
                   fmt(std::hypot(ex, ey) / bd.clearance) + " C)");
      continue;
    }
    ContactPair c;
    if (!compile_contact(j, h, r, r + bd.clearance, bd.contact, p + "/contact", p, &c)) continue;
    Bearing b;
    b.journal = j;
    b.housing = h;
    b.name = c.name;
    b.model = bd.model;
    b.radius = r;
    b.length = bd.length;
    b.clearance = bd.clearance;
    b.viscosity = bd.viscosity;
    b.force_factor = bd.viscosity * r * std::pow(bd.length, 3) / (4.0 * bd.clearance * bd.clearance);
    b.couette_factor = 2.0 * kPi * bd.viscosity * r * r * r * bd.length / bd.clearance;
    b.eps_max = bd.max_film_eccentricity;
    b.contact = static_cast<int>(m.contacts.size());
    c.bearing = static_cast<int>(m.bearings.size());
    m.contacts.push_back(c);
    m.bearings.push_back(b);
  }
}

}  // namespace rotordem::core::detail

namespace rotordem::core {

void add_film_forces(const Model& m, const ForceFrame& fr, Workspace& ws, Eigen::VectorXd& f) {
  for (std::size_t i = 0; i < m.bearings.size(); ++i) {
    const Bearing& b = m.bearings[i];
    const Kinematics j = kinematics(m, b.journal, fr.q, fr.v);
    const Kinematics h = kinematics(m, b.housing, fr.q, fr.v);
    const double dx = j.x - h.x, dy = j.y - h.y;
    FilmEval& ev = ws.film_eval[i];
    if (dx * dx + dy * dy >= b.clearance * b.clearance) {
      ev = FilmEval{};  // film broken: the metal contact pair carries the load
      ev.eccentricity = std::sqrt(dx * dx + dy * dy) / b.clearance;
      continue;
    }
    ev = evaluate_film(b, dx, dy, j.vx - h.vx, j.vy - h.vy, fr.rate(m, b.journal),
                       fr.rate(m, b.housing));
    if (ev.clamped) ++ws.film_clamped_evaluations;
    if (ev.eccentricity > ws.film_eccentricity_bound[i] && ws.refine == RefineReason::none) {
      ws.refine = RefineReason::film;
      ws.refine_index = static_cast<int>(i);
      ws.refine_value = ev.eccentricity;
    }
    add_force(m, b.journal, ev.fx, ev.fy, f);
    add_force(m, b.housing, -ev.fx, -ev.fy, f);
    add_torque(m, b.journal, ev.torque_journal, ws.drive_torque, f);
    add_torque(m, b.housing, ev.torque_housing, ws.drive_torque, f);
  }
}

}  // namespace rotordem::core
