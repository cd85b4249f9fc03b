// Shaft operators (core/forces/shaft.h): their pool. (Their compile step is the shaft meshing
// of core/model/compile.cc and core/model/shaft_beam.cc.)
#include "core/forces/shaft.h"

#include "core/model/workspace.h"

namespace rotordem::core {

void add_shaft_forces(const Model& m, const ForceFrame& fr, Workspace& ws, Eigen::VectorXd& f) {
  for (const ShaftOperator& s : m.shafts) {
    const int n = static_cast<int>(s.nodes.size());
    for (int dir = 0; dir < 2; ++dir) {
      for (int k = 0; k < n; ++k) {
        const int e = s.nodes[k];
        ws.shaft_w[k] = m.dof[e] >= 0 ? fr.q[m.dof[e] + dir] : m.rest_position[e][dir];
      }
      s.beam.apply(ws.shaft_w.data(), ws.shaft_f.data(), ws.shaft_scratch.data());
      for (int k = 0; k < n; ++k) {
        const int d = m.dof[s.nodes[k]];
        if (d >= 0) f[d + dir] += ws.shaft_f[k];
      }
      if (s.beta > 0.0) {
        for (int k = 0; k < n; ++k) {
          const int d = m.dof[s.nodes[k]];
          ws.shaft_w[k] = d >= 0 ? fr.v[d + dir] : 0.0;
        }
        s.beam.apply(ws.shaft_w.data(), ws.shaft_f.data(), ws.shaft_scratch.data());
        for (int k = 0; k < n; ++k) {
          const int d = m.dof[s.nodes[k]];
          if (d >= 0) f[d + dir] += s.beta * ws.shaft_f[k];
        }
      }
    }
  }
}

}  // namespace rotordem::core
