// CompileContext: what every interaction's compile step shares (internal to compile()).
//
// compile() (core/model/compile.cc) indexes the elements, expands the shafts and lays out the
// DOFs, then calls the compile step of each interaction kind; those live in the interaction's
// own file (core/forces/<law>.cc), next to its evaluation, and report every problem through
// error()/warning() with its JSON Pointer so that a user sees all of them at once.
#pragma once

#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/model/compile.h"
#include "core/model/model.h"
#include "core/model/scene.h"

namespace rotordem::core::detail {

inline std::string fmt(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

inline std::string ptr(const std::string& base, std::size_t i, const std::string& field = "") {
  std::string p = base + "/" + std::to_string(i);
  if (!field.empty()) p += "/" + field;
  return p;
}

struct CompileContext {
  CompileContext(const Scene& s, Model* m) : scene(s), elements(s.elements), model(m) {
    for (std::size_t i = 0; i < s.elements.size(); ++i) element_pointer.push_back(ptr("/elements", i));
  }

  const Scene& scene;
  CompileResult result;
  std::vector<ElementDesc> elements;            // scene elements + generated shaft nodes
  std::vector<std::string> element_pointer;     // JSON pointer of each element
  std::vector<TorsionLinkDesc> shaft_torsion;   // generated torsion links
  std::map<std::string, int> index;
  Model* model = nullptr;

  void error(const std::string& pointer, const std::string& message) {
    result.errors.push_back({pointer, message});
  }
  void warning(const std::string& pointer, const std::string& message) {
    result.warnings.push_back({pointer, message});
  }
  bool finite_positive(double x, const std::string& pointer, const std::string& what) {
    if (std::isfinite(x) && x > 0.0) return true;
    error(pointer, what + " must be a finite number > 0, got " + fmt(x));
    return false;
  }
  bool finite_nonnegative(double x, const std::string& pointer, const std::string& what) {
    if (std::isfinite(x) && x >= 0.0) return true;
    error(pointer, what + " must be a finite number >= 0, got " + fmt(x));
    return false;
  }
  int lookup(const std::string& name, const std::string& pointer) {
    auto it = index.find(name);
    if (it == index.end()) {
      error(pointer, "unknown element \"" + name + "\"");
      return -1;
    }
    return it->second;
  }
  bool moving(int e) const { return elements[e].support.kind != SupportKind::fixed; }
  double body_mass_of(int e) const {
    const Model& m = *model;
    if (m.dof[e] < 0 || m.inv_inertia.size() == 0) return elements[e].mass;
    return 1.0 / m.inv_inertia[m.dof[e]];
  }

  std::set<std::pair<int, int>> pairs;  // (inner, outer) of every compiled contact and bearing

  // ---- the compile step of each interaction kind, in its module's file ----
  void compile_bending_links();  // core/forces/bending.cc
  void compile_torsion_links();  // core/forces/torsion.cc (user links, then the shafts')
  void compile_contacts();       // core/forces/hertz_contact.cc (rub-impact pairs)
  void compile_bearings();       // core/forces/oil_film.cc (film + its metal contact)
  void compile_unbalances();     // core/forces/unbalance.cc
  // The contact law of one pair (a rub pair's, or a bearing's metal contact); see
  // core/forces/hertz_contact.cc.
  bool compile_contact(int inner, int outer, double r_inner, double r_outer,
                       const ContactLawDesc& law, const std::string& p, const std::string& pair,
                       ContactPair* out);
};

}  // namespace rotordem::core::detail
