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

void reduced_coordinates(const ReducedBlock& b, int dir, double t, const Eigen::VectorXd& q,
                         const Eigen::VectorXd& v, const Workspace& ws, double* rq, double* rv) {
  const int n = b.size, stride = b.stride(), at = b.offset + dir;
  if (b.lateral) {
    for (int j = 0; j < n; ++j) {
      rq[j] = q[at + j * stride];
      rv[j] = v[at + j * stride];
    }
    return;
  }
  const int nb = n - b.num_modes;
  const double ref = b.driven ? ws.drive.phase(t) : q[at];
  const double ref_rate = b.driven ? ws.drive.omega(t) : v[at];
  for (int j = 0; j < n; ++j) {
    rq[j] = j < nb ? q[at + j] - ref : q[at + j];
    rv[j] = j < nb ? v[at + j] - ref_rate : v[at + j];
  }
}

void add_reduced_shaft_forces(const Model& m, const ForceFrame& fr, Workspace& ws,
                              Eigen::VectorXd& f) {
  for (const ReducedBlock& b : m.reduced_blocks) {
    const int n = b.size, stride = b.stride();
    double* rq = ws.reduced_q.data();
    double* rv = ws.reduced_v.data();
    for (int dir = 0; dir < (b.lateral ? 2 : 1); ++dir) {
      reduced_coordinates(b, dir, fr.t, fr.q, fr.v, ws, rq, rv);
      double* fb = f.data() + b.offset + dir;
      for (int j = 0; j < n; ++j) {
        const double qj = rq[j], vj = rv[j];
        for (int i = 0; i < n; ++i) {
          fb[i * stride] -= b.stiffness(i, j) * qj + b.damping(i, j) * vj;
        }
      }
      if (b.driven) {
        const double alpha = ws.drive.accel(fr.t);
        double reaction = 0.0;
        for (int j = 0; j < n; ++j) {
          if (alpha != 0.0) fb[j * stride] -= b.driven_inertia[j] * alpha;
          reaction += b.reaction_stiffness[j] * rq[j] + b.reaction_damping[j] * rv[j];
        }
        ws.drive_torque += reaction;  // the drive holds the speed against -reaction
      }
    }
  }
}

}  // namespace rotordem::core
