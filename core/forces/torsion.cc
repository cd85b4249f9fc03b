// Torsion links (core/forces/torsion.h): their compile step and their pool.
#include "core/forces/torsion.h"

#include "core/forces/dynamics.h"
#include "core/model/compile_context.h"
#include "core/model/workspace.h"


namespace rotordem::core::detail {

void CompileContext::compile_torsion_links() {
  Model& m = *model;
  std::vector<TorsionLinkDesc> all = scene.torsion_links;
  const std::size_t num_user_torsion = all.size();
  all.insert(all.end(), shaft_torsion.begin(), shaft_torsion.end());
  for (std::size_t i = 0; i < all.size(); ++i) {
    const TorsionLinkDesc& l = all[i];
    const std::string p = i < num_user_torsion ? ptr("/torsion_links", i) : std::string("/shafts");
    const int a = lookup(l.a, p + "/a"), b = lookup(l.b, p + "/b");
    finite_nonnegative(l.stiffness, p + "/stiffness", "stiffness");
    finite_nonnegative(l.damping, p + "/damping", "damping");
    if (a < 0 || b < 0) continue;
    if (a == b) {
      error(p + "/b", "a torsion link needs two different elements");
      continue;
    }
    if (elements[a].spin == SpinMode::none || elements[b].spin == SpinMode::none) {
      error(p + (elements[a].spin == SpinMode::none ? "/a" : "/b"),
            "both ends of a torsion link must spin (driven or free)");
      continue;
    }
    if (elements[a].spin != SpinMode::free && elements[b].spin != SpinMode::free) {
      error(p, "a torsion link needs at least one free-spin end (both are driven)");
      continue;
    }
    m.torsion.push_back({a, b, l.stiffness, l.damping, i >= num_user_torsion});
  }
}

}  // namespace rotordem::core::detail

namespace rotordem::core {

void add_torsion_moments(const Model& m, const ForceFrame& fr, Workspace& ws, Eigen::VectorXd& f) {
  for (const TorsionLink& l : m.torsion) {
    const double dphi = spin_angle(m, ws, l.a, fr.t, fr.q) - spin_angle(m, ws, l.b, fr.t, fr.q);
    const double moment = torsion_moment(l, dphi, fr.rate(m, l.a) - fr.rate(m, l.b));
    add_torque(m, l.a, moment, ws.drive_torque, f);
    add_torque(m, l.b, -moment, ws.drive_torque, f);
  }
}

}  // namespace rotordem::core
