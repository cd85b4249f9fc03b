// Bending links (core/forces/bending.h): their compile step.
#include "core/model/compile_context.h"


namespace rotordem::core::detail {

void CompileContext::compile_bending_links() {
  Model& m = *model;
  for (std::size_t i = 0; i < scene.bending_links.size(); ++i) {
    const BendingLinkDesc& l = scene.bending_links[i];
    const std::string p = ptr("/bending_links", i);
    const int a = lookup(l.a, p + "/a"), b = lookup(l.b, p + "/b");
    finite_nonnegative(l.stiffness, p + "/stiffness", "stiffness");
    finite_nonnegative(l.damping, p + "/damping", "damping");
    if (a < 0 || b < 0) continue;
    if (a == b) {
      error(p + "/b", "a bending link needs two different elements");
      continue;
    }
    if (l.rigid) {
      if (!moving(a) || !moving(b)) {
        error(p + "/rigid", "a rigid link needs two free elements (to hold an element fixed, "
                            "make it fixed)");
      }
      continue;  // joined into one body by rigid_bodies()
    }
    if (!moving(a) && !moving(b)) {
      warning(p, "both ends are fixed: the link carries no force");
      continue;
    }
    m.bending.push_back({a, b, l.stiffness, l.damping});
  }
}

}  // namespace rotordem::core::detail
