#include "core/study/modes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "core/forces/oil_film.h"
#include "core/study/modes_linear.h"
#include "core/study/modes_parts.h"
#include "core/run/simulate.h"

namespace rotordem::core {

namespace {

using namespace modes_detail;  // the pieces of the analysis (modes_parts.h)

// Two stiffness matrices are "the same" (x and y problems identical) within this relative
// difference of their largest entry.
constexpr double kIsotropyTolerance = 1e-12;
// A DOF's own mass (its DEM mass minus the lumped shaft share) is zero below this fraction
// of the DEM mass: the difference of two equal sums.
constexpr double kOwnMassRounding = 1e-12;
// A generated torsion link is recognised by its stiffness GJ/L to this relative precision.
constexpr double kLinkMatch = 1e-9;

// ---- shaft geometry from the scene (the FE check's distributed mass) ----
struct ShaftInterval {
  double length = 0.0;            // [m]
  double mass_per_length = 0.0;   // [kg/m]
  double polar_per_length = 0.0;  // [kg m] rho J
  double torsion_stiffness = 0.0; // [N m^2] G J (0 for a shaft without torsion)
};

const ShaftDesc* scene_shaft(const Scene& scene, const std::string& name) {
  for (const ShaftDesc& sh : scene.shafts) {
    if (sh.name == name) return &sh;
  }
  return nullptr;
}

std::vector<ShaftInterval> shaft_intervals(const ShaftDesc& sh, const ShaftBeam& beam) {
  std::vector<double> bounds{0.0};
  for (const ShaftSegmentDesc& g : sh.segments) bounds.push_back(bounds.back() + g.length);
  const std::vector<double>& z = beam.positions();
  std::vector<ShaftInterval> out;
  for (std::size_t k = 0; k + 1 < z.size(); ++k) {
    const double mid = 0.5 * (z[k] + z[k + 1]);
    std::size_t seg = sh.segments.size() - 1;
    for (std::size_t s = 1; s < bounds.size(); ++s) {
      if (mid <= bounds[s]) {
        seg = s - 1;
        break;
      }
    }
    const ShaftSegmentDesc& g = sh.segments[seg];
    const double d2 = g.outer_diameter * g.outer_diameter - g.inner_diameter * g.inner_diameter;
    const double d4 = std::pow(g.outer_diameter, 4) - std::pow(g.inner_diameter, 4);
    const double polar_moment = kPi * d4 / 32.0;
    ShaftInterval iv;
    iv.length = z[k + 1] - z[k];
    iv.mass_per_length = g.density * 0.25 * kPi * d2;
    iv.polar_per_length = g.density * polar_moment;
    iv.torsion_stiffness = sh.torsion ? g.shear_modulus * polar_moment : 0.0;
    out.push_back(iv);
  }
  return out;
}

double own_part(double total, double lumped) {
  const double own = total - lumped;
  return own > kOwnMassRounding * total ? own : 0.0;
}

// ---- eigen-solutions ----

// Frequencies [Hz] of K phi = lambda M phi (M symmetric positive semi-definite), ascending,
// with rigid-body modes (|lambda| below the relative tolerance) at 0. DOFs without mass (a
// massless shaft's slopes and interior nodes) are condensed out statically first.
std::vector<double> generalized_frequencies(const Eigen::MatrixXd& k, const Eigen::MatrixXd& mass) {
  std::vector<int> massive, massless;
  for (Eigen::Index i = 0; i < k.rows(); ++i) {
    (mass(i, i) > 0.0 ? massive : massless).push_back(static_cast<int>(i));
  }
  if (massive.empty()) return {};
  Eigen::MatrixXd kc = sub_matrix(k, massive);
  if (!massless.empty()) {
    const Eigen::Index nm = static_cast<Eigen::Index>(massive.size());
    const Eigen::Index n0 = static_cast<Eigen::Index>(massless.size());
    Eigen::MatrixXd coupling(n0, nm);
    for (Eigen::Index i = 0; i < n0; ++i) {
      for (Eigen::Index j = 0; j < nm; ++j) coupling(i, j) = k(massless[i], massive[j]);
    }
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(sub_matrix(k, massless));
    if (!lu.isInvertible()) throw std::runtime_error("FE check: a massless part is unrestrained");
    kc -= coupling.transpose() * lu.solve(coupling);
    kc = 0.5 * (kc + kc.transpose()).eval();
  }
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(
      kc, sub_matrix(mass, massive), Eigen::EigenvaluesOnly | Eigen::Ax_lBx);
  if (solver.info() != Eigen::Success) throw std::runtime_error("FE check: eigensolver failed");
  const Eigen::VectorXd& lambda = solver.eigenvalues();
  // Rigid-body modes: the null space of the condensed K (relative to K's largest eigenvalue,
  // independent of the masses), as linear_modes() counts them.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ksolver(kc, Eigen::EigenvaluesOnly);
  const double kscale = ksolver.eigenvalues().cwiseAbs().maxCoeff();
  Eigen::Index nullity = 0;
  for (Eigen::Index i = 0; i < kc.rows(); ++i) {
    nullity += std::abs(ksolver.eigenvalues()[i]) <= kRigidBodyTolerance * kscale ? 1 : 0;
  }
  std::vector<double> out;
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    const bool zero = i < nullity;
    out.push_back(zero ? 0.0 : std::sqrt(std::max(lambda[i], 0.0)) / kTwoPi);
  }
  return out;
}

// Hermite beam element (w1, t1, w2, t2): stiffness EI/l^3 [...] and consistent mass mu l/420 [...].
void hermite_element(double ei, double mu, double l, Eigen::Matrix4d* k, Eigen::Matrix4d* mass) {
  *k << 12, 6 * l, -12, 6 * l,              //
      6 * l, 4 * l * l, -6 * l, 2 * l * l,  //
      -12, -6 * l, 12, -6 * l,              //
      6 * l, 2 * l * l, -6 * l, 4 * l * l;
  *k *= ei / (l * l * l);
  *mass << 156, 22 * l, 54, -13 * l,           //
      22 * l, 4 * l * l, 13 * l, -3 * l * l,   //
      54, 13 * l, 156, -22 * l,                //
      -13 * l, -3 * l * l, -22 * l, 4 * l * l;
  *mass *= mu * l / 420.0;
}

void scatter(Eigen::MatrixXd& big, const Eigen::Matrix4d& e, const std::array<int, 4>& idx) {
  for (int i = 0; i < 4; ++i) {
    if (idx[i] < 0) continue;
    for (int j = 0; j < 4; ++j) {
      if (idx[j] >= 0) big(idx[i], idx[j]) += e(i, j);
    }
  }
}

// FE check of one undamped lateral direction: the DEM system without its shaft operators,
// own masses only, plus Hermite elements with consistent mass for every shaft interval.
std::vector<double> fe_lateral(const Scene& scene, const Model& m, const Reduction& red,
                               const DirectionIndex& di, int dir) {
  const LateralSystem base = lateral_system(m, /*with_shafts=*/false);
  const Eigen::MatrixXd k0 = sub_matrix(reduce_matrix(base.k, red), di.reduced);
  // Own masses: the DEM DOF masses minus the lumped shaft shares, per translational DOF.
  Eigen::VectorXd lumped = Eigen::VectorXd::Zero(m.num_translational_dof);
  std::vector<std::vector<ShaftInterval>> intervals;
  for (const ShaftOperator& op : m.shafts) {
    const ShaftDesc* sh = scene_shaft(scene, op.name);
    if (!sh) throw std::invalid_argument("FE check: shaft \"" + op.name + "\" is not in the scene");
    intervals.push_back(shaft_intervals(*sh, op.beam));
    for (std::size_t k = 0; k < intervals.back().size(); ++k) {
      const double half = 0.5 * intervals.back()[k].mass_per_length * intervals.back()[k].length;
      for (int e : {op.nodes[k], op.nodes[k + 1]}) {
        const int d = tdof(m, e, dir);
        if (d >= 0) lumped[d] += half;
      }
    }
  }
  const Eigen::VectorXd total = sub_vector(reduce_vector(base.mass, red), di.reduced);
  const Eigen::VectorXd lumped_red = sub_vector(reduce_vector(lumped, red), di.reduced);
  // DOF count: the DEM DOFs, a slope per shaft node, (w, slope) per interior FE node.
  const int n0 = static_cast<int>(di.reduced.size());
  int n = n0;
  for (std::size_t s = 0; s < m.shafts.size(); ++s) {
    n += static_cast<int>(m.shafts[s].nodes.size()) +
         2 * (kFeSubdivisions - 1) * static_cast<int>(intervals[s].size());
  }
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n), mass = Eigen::MatrixXd::Zero(n, n);
  k.topLeftCorner(n0, n0) = k0;
  for (int i = 0; i < n0; ++i) mass(i, i) = own_part(total[i], lumped_red[i]);
  int next = n0;
  for (std::size_t s = 0; s < m.shafts.size(); ++s) {
    const ShaftOperator& op = m.shafts[s];
    const std::vector<double>& ei = op.beam.flexural_rigidity();
    std::vector<int> node_w, node_t;
    for (int e : op.nodes) {
      const int d = tdof(m, e, dir);
      const int r = d < 0 ? -1 : red.map[d];
      node_w.push_back(r < 0 ? -1 : di.sub_of[r]);
      node_t.push_back(next++);
    }
    for (std::size_t iv = 0; iv < intervals[s].size(); ++iv) {
      const double l = intervals[s][iv].length / kFeSubdivisions;
      Eigen::Matrix4d ke, me;
      hermite_element(ei[iv], intervals[s][iv].mass_per_length, l, &ke, &me);
      int w0 = node_w[iv], t0 = node_t[iv];
      for (int sub = 0; sub < kFeSubdivisions; ++sub) {
        int w1 = node_w[iv + 1], t1 = node_t[iv + 1];
        if (sub + 1 < kFeSubdivisions) {
          w1 = next++;
          t1 = next++;
        }
        scatter(k, ke, {w0, t0, w1, t1});
        scatter(mass, me, {w0, t0, w1, t1});
        w0 = w1;
        t0 = t1;
      }
    }
  }
  return generalized_frequencies(k, mass);
}

// ---- torsion ----
struct TorsionSystem {
  Eigen::MatrixXd k;
  Eigen::VectorXd inertia;
};

TorsionSystem torsion_system(const Model& m, const std::vector<bool>& skip_link) {
  const int nt = m.num_translational_dof;
  const int n = m.num_dof - nt;
  TorsionSystem s{Eigen::MatrixXd::Zero(n, n), Eigen::VectorXd::Zero(n)};
  for (int i = 0; i < n; ++i) s.inertia[i] = 1.0 / m.inv_inertia[nt + i];
  for (std::size_t i = 0; i < m.torsion.size(); ++i) {
    if (!skip_link.empty() && skip_link[i]) continue;
    const TorsionLink& l = m.torsion[i];
    const int a = m.spin_dof[l.a] < 0 ? -1 : m.spin_dof[l.a] - nt;
    const int b = m.spin_dof[l.b] < 0 ? -1 : m.spin_dof[l.b] - nt;
    add_spring(s.k, nullptr, a, 0.0, b, 0.0, l.k);
  }
  return s;
}

// FE check of the torsional problem: the shafts' GJ/L links replaced by linear rod elements
// with consistent polar mass, own polar inertias at the nodes.
std::vector<double> fe_torsion(const Scene& scene, const Model& m) {
  const int nt = m.num_translational_dof;
  std::vector<bool> skip(m.torsion.size(), false);
  std::vector<std::vector<ShaftInterval>> intervals;
  Eigen::VectorXd lumped = Eigen::VectorXd::Zero(m.num_dof - nt);
  for (const ShaftOperator& op : m.shafts) {
    const ShaftDesc* sh = scene_shaft(scene, op.name);
    if (!sh) throw std::invalid_argument("FE check: shaft \"" + op.name + "\" is not in the scene");
    intervals.push_back(shaft_intervals(*sh, op.beam));
    if (!sh->torsion) continue;
    for (std::size_t k = 0; k < intervals.back().size(); ++k) {
      const ShaftInterval& iv = intervals.back()[k];
      const int a = op.nodes[k], b = op.nodes[k + 1];
      const double kt = iv.torsion_stiffness / iv.length;
      for (std::size_t i = 0; i < m.torsion.size(); ++i) {
        const TorsionLink& l = m.torsion[i];
        if (!skip[i] && l.a == a && l.b == b && std::abs(l.k - kt) <= kLinkMatch * kt) {
          skip[i] = true;
          break;
        }
      }
      for (int e : {a, b}) {
        if (m.spin_dof[e] >= 0) lumped[m.spin_dof[e] - nt] += 0.5 * iv.polar_per_length * iv.length;
      }
    }
  }
  const TorsionSystem base = torsion_system(m, skip);
  const int n0 = static_cast<int>(base.inertia.size());
  int n = n0;
  for (std::size_t s = 0; s < m.shafts.size(); ++s) {
    if (scene_shaft(scene, m.shafts[s].name)->torsion) {
      n += (kFeSubdivisions - 1) * static_cast<int>(intervals[s].size());
    }
  }
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n), mass = Eigen::MatrixXd::Zero(n, n);
  k.topLeftCorner(n0, n0) = base.k;
  for (int i = 0; i < n0; ++i) mass(i, i) = own_part(base.inertia[i], lumped[i]);
  int next = n0;
  for (std::size_t s = 0; s < m.shafts.size(); ++s) {
    const ShaftOperator& op = m.shafts[s];
    if (!scene_shaft(scene, op.name)->torsion) continue;
    for (std::size_t iv = 0; iv < intervals[s].size(); ++iv) {
      const ShaftInterval& in = intervals[s][iv];
      const double l = in.length / kFeSubdivisions;
      const double ke = in.torsion_stiffness / l, me = in.polar_per_length * l / 6.0;
      const int first = m.spin_dof[op.nodes[iv]], last = m.spin_dof[op.nodes[iv + 1]];
      int a = first < 0 ? -1 : first - nt;
      for (int sub = 0; sub < kFeSubdivisions; ++sub) {
        const int b = sub + 1 < kFeSubdivisions ? next++ : (last < 0 ? -1 : last - nt);
        add_spring(k, nullptr, a, 0.0, b, 0.0, ke);
        if (a >= 0) mass(a, a) += 2.0 * me;
        if (b >= 0) mass(b, b) += 2.0 * me;
        if (a >= 0 && b >= 0) {
          mass(a, b) += me;
          mass(b, a) += me;
        }
        a = b;
      }
    }
  }
  return generalized_frequencies(k, mass);
}

}  // namespace

LateralStatics lateral_statics(const Model& model, int direction, const Eigen::VectorXd& loads,
                               bool with_gravity) {
  if (direction != 0 && direction != 1) throw std::invalid_argument("direction must be 0 or 1");
  if (loads.size() != model.num_elements) {
    throw std::invalid_argument("lateral_statics: one load per element expected");
  }
  const Model& m = model;
  LateralSystem s = lateral_system(m, true);
  Eigen::VectorXd p = Eigen::VectorXd::Zero(m.num_translational_dof);
  for (int e = 0; e < m.num_elements; ++e) {
    const int d = tdof(m, e, direction);
    if (d >= 0) p[d] += loads[e];
  }
  if (with_gravity) p += m.gravity_force.head(m.num_translational_dof);
  const Reduction red = pin_journals(m, true);
  const DirectionIndex di = direction_index(red, direction);
  const Eigen::MatrixXd k = sub_matrix(reduce_matrix(s.k, red), di.reduced);
  const Eigen::VectorXd rhs = sub_vector(reduce_vector(s.b + p, red), di.reduced);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(k);
  if (k.rows() > 0 && !lu.isInvertible()) {
    throw std::runtime_error("lateral_statics: the system has a rigid-body motion (an element "
                             "or shaft held by nothing)");
  }
  const Eigen::VectorXd w = k.rows() > 0 ? Eigen::VectorXd(lu.solve(rhs)) : Eigen::VectorXd();
  LateralStatics out;
  out.deflection.resize(m.num_elements);
  for (int e = 0; e < m.num_elements; ++e) {
    const int d = tdof(m, e, direction);
    const int r = d < 0 ? -1 : red.map[d];
    out.deflection[e] = r < 0 ? m.rest_position[e][direction] : w[di.sub_of[r]];
  }
  // Reactions: a held element (fixed, or a journal pinned to its housing) is in equilibrium
  // under the elastic forces, its load and its constraint; a spring support is the spring.
  const Eigen::VectorXd f = element_forces(m, direction, out.deflection);
  Eigen::VectorXd load = loads;
  if (with_gravity) {
    for (int e = 0; e < m.num_elements; ++e) load[e] += m.mass[e] * m.gravity[direction];
  }
  out.reaction = Eigen::VectorXd::Zero(m.num_elements);
  std::vector<bool> pinned(m.num_elements, false);
  for (const Bearing& b : m.bearings) pinned[b.journal] = true;
  for (int e = 0; e < m.num_elements; ++e) {
    if (m.dof[e] < 0 || pinned[e]) out.reaction[e] = -(f[e] + load[e]);
  }
  for (const SupportSpring& sp : m.supports) {
    if (!pinned[sp.element]) {
      out.reaction[sp.element] =
          -(direction == 0 ? sp.kx : sp.ky) * (out.deflection[sp.element] - sp.anchor[direction]);
    }
  }
  return out;
}

namespace {

// analyse_modes(): the stages in order, assembling the report (the pieces are in
// modes_parts.h).
class Analysis {
 public:
  Analysis(const Scene& scene, const Model& m, const ModesOptions& o)
      : scene_(scene), m_(m), o_(o), omega_(rpm_to_rad_s(o.speed_rpm)) {}

  ModesReport run() {
    if (!(o_.speed_rpm >= 0.0) || !std::isfinite(o_.speed_rpm)) {
      throw std::invalid_argument("speed_rpm must be a finite number >= 0");
    }
    if (o_.max_modes < 1) throw std::invalid_argument("max_modes must be >= 1");
    r_.speed_rpm = o_.speed_rpm;
    list_nodes();
    assumptions();
    if (o_.speed_rpm > 0.0) {
      lateral_at_speed();
    } else {
      lateral_at_rest();
    }
    torsional();
    spans();
    return std::move(r_);
  }

 private:
  const Scene& scene_;
  const Model& m_;
  const ModesOptions& o_;
  const double omega_;
  ModesReport r_;
  std::vector<int> node_of_element_;  // element -> index into r_.nodes, -1

  void list_nodes() {
    std::vector<std::string> shaft(m_.num_elements);
    std::vector<double> position(m_.num_elements, 0.0);
    for (const ShaftOperator& op : m_.shafts) {
      for (std::size_t k = 0; k < op.nodes.size(); ++k) {
        if (!shaft[op.nodes[k]].empty()) continue;  // a hinged coupling: the first shaft
        shaft[op.nodes[k]] = op.name;
        position[op.nodes[k]] = op.beam.positions()[k];
      }
    }
    node_of_element_.assign(m_.num_elements, -1);
    for (int e = 0; e < m_.num_elements; ++e) {
      if (m_.dof[e] < 0 && m_.spin_dof[e] < 0 && shaft[e].empty()) continue;
      ModeNode nd;
      nd.element = e;
      nd.name = m_.element_names[e];
      nd.shaft = shaft[e];
      nd.position = position[e];
      if (m_.dof[e] >= 0) nd.mass = 1.0 / m_.inv_inertia[m_.dof[e]];
      if (m_.spin_dof[e] >= 0) nd.polar_inertia = 1.0 / m_.inv_inertia[m_.spin_dof[e]];
      node_of_element_[e] = static_cast<int>(r_.nodes.size());
      r_.nodes.push_back(nd);
    }
  }

  void assumptions() {
    auto& a = r_.assumptions;
    a.push_back("shafts: Euler-Bernoulli beams condensed exactly onto their DEM nodes (the "
                "three-moment equations with settlement at every node); shaft mass lumped at "
                "the nodes; no rotary inertia, hence no gyroscopic coupling");
    a.push_back("rub contacts (and the metal contact of every bearing) are open at rest and "
                "carry no linear stiffness");
    if (o_.speed_rpm > 0.0) {
      a.push_back("oil films: linearised (8 coefficients) at the static equilibrium under "
                  "gravity at " + fmt(o_.speed_rpm) + " rpm, every spinning element at that "
                  "speed, without unbalance");
    } else {
      a.push_back("oil films at rest: no stiffness without rotation, so each journal is pinned "
                  "to its housing (use --rpm for the speed-dependent film coefficients)");
    }
    a.push_back("torsion: driven elements follow the drive and are clamped ends; undamped");
    a.push_back("FE check: the same system with every shaft modelled by Hermite beam (torsion: "
                "rod) elements with distributed consistent mass, " +
                std::to_string(kFeSubdivisions) + " per DEM interval; it measures the DEM's "
                "lumped-mass discretisation (undamped problems only)");
  }

  Mode real_mode(double frequency_hz, bool rigid, const std::string& direction,
                 const Eigen::VectorXd& node_shape) {
    Mode md;
    md.frequency_hz = frequency_hz;
    md.rigid_body = rigid;
    md.direction = direction;
    md.shape = unit_shape(node_shape);
    return md;
  }

  void lateral_at_rest() {
    ModeProblem& p = r_.lateral;
    p.description = "lateral bending, undamped, at rest: oil-film journals pinned to their "
                    "housings";
    const LateralSystem s = lateral_system(m_, true);
    const Reduction red = pin_journals(m_, true);
    const Eigen::MatrixXd k = reduce_matrix(s.k, red);
    const Eigen::VectorXd mass = reduce_vector(s.mass, red);
    DirectionIndex di[2] = {direction_index(red, 0), direction_index(red, 1)};
    const Eigen::MatrixXd kx = sub_matrix(k, di[0].reduced), ky = sub_matrix(k, di[1].reduced);
    const double scale = kx.size() > 0 ? kx.cwiseAbs().maxCoeff() : 0.0;
    const bool isotropic = kx.rows() == ky.rows() &&
                           (kx.rows() == 0 || (kx - ky).cwiseAbs().maxCoeff() <= kIsotropyTolerance * scale);
    struct Entry {
      Mode mode;
      int rank;
    };
    std::vector<Entry> entries;
    p.num_dof = red.size;
    std::vector<std::vector<double>> fe(2);
    for (int dir = 0; dir < (isotropic ? 1 : 2); ++dir) {
      const Eigen::MatrixXd kd = dir == 0 ? kx : ky;
      const LinearModes lm = linear_modes(kd, sub_vector(mass, di[dir].reduced), {});
      p.num_rigid_body += lm.num_rigid_body * (isotropic ? 2 : 1);
      for (int i = 0; i < lm.num_modes(); ++i) {
        Eigen::VectorXd shape = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(r_.nodes.size()));
        for (std::size_t n = 0; n < r_.nodes.size(); ++n) {
          const int d = tdof(m_, r_.nodes[n].element, dir);
          const int rr = d < 0 ? -1 : red.map[d];
          if (rr >= 0) shape[static_cast<Eigen::Index>(n)] = lm.shapes(di[dir].sub_of[rr], i);
        }
        entries.push_back({real_mode(lm.omega[i] / kTwoPi, lm.rigid_body[i],
                                     isotropic ? "x=y" : (dir == 0 ? "x" : "y"), shape),
                           i});
      }
      if (o_.fe_check && !m_.shafts.empty()) fe[dir] = fe_lateral(scene_, m_, red, di[dir], dir);
    }
    std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
      return a.mode.frequency_hz < b.mode.frequency_hz;
    });
    for (Entry& e : entries) {
      const int dir = e.mode.direction == "y" ? 1 : 0;
      if (e.rank < static_cast<int>(fe[dir].size())) e.mode.fe_check_hz = fe[dir][e.rank];
      if (static_cast<int>(p.modes.size()) < o_.max_modes) p.modes.push_back(std::move(e.mode));
    }
    p.fe_check = !o_.fe_check          ? "not requested"
                 : m_.shafts.empty()   ? "no shaft: the DEM model is the FE model"
                 : "mode of the same rank (ascending) in the same direction";
    if (isotropic) {
      p.description += "; x and y are identical problems, each frequency is a pair (x and y)";
    }
  }

  void lateral_at_speed() {
    ModeProblem& p = r_.lateral;
    p.damped = true;
    p.description = "lateral bending at " + fmt(o_.speed_rpm) +
                    " rpm, damped: oil films linearised at the static equilibrium; x and y "
                    "coupled; complex modes s = -zeta omega_n +- i omega_d";
    p.fe_check = "undamped problems only";
    LateralSystem s = lateral_system(m_, true);
    s.b += m_.gravity_force.head(m_.num_translational_dof);
    const Eigen::VectorXd q = static_equilibrium(m_, s, omega_, o_.speed_rpm);
    for (const ModeNode& nd : r_.nodes) {
      r_.equilibrium.push_back({element_position(m_, nd.element, 0, q),
                                element_position(m_, nd.element, 1, q)});
    }
    Eigen::MatrixXd k = s.k, c = s.c;
    r_.bearings = linearise_films(m_, q, omega_, k, c);
    for (const ContactPair& cp : m_.contacts) {
      if (cp.bearing >= 0) continue;
      double dx = 0.0, dy = 0.0;
      for (int dir = 0; dir < 2; ++dir) {
        const double d = element_position(m_, cp.inner, dir, q) - element_position(m_, cp.outer, dir, q);
        (dir == 0 ? dx : dy) = d;
      }
      if (std::hypot(dx, dy) >= cp.gap) {
        r_.warnings.push_back("contact " + cp.name + " is closed at the static equilibrium (" +
                              fmt(std::hypot(dx, dy) * 1e6) + " um from centre, gap " +
                              fmt(cp.gap * 1e6) + " um); its stiffness is not in the modes");
      }
    }
    damped_modes(k, c, s.mass);
  }

  // The damped eigenproblem (modes_damped.cc), its lowest oscillating modes reported and an
  // unstable one warned about.
  void damped_modes(const Eigen::MatrixXd& k, const Eigen::MatrixXd& c, const Eigen::VectorXd& mass) {
    ModeProblem& p = r_.lateral;
    const int n = static_cast<int>(mass.size());
    p.num_dof = n;
    if (n == 0) return;
    const DampedSpectrum sp = solve_damped(k, c, mass);
    p.num_rigid_body += sp.num_rigid_body;
    p.num_overdamped += sp.num_overdamped;
    for (const Eigen::Index i : sp.oscillating) {
      if (static_cast<int>(p.modes.size()) >= o_.max_modes) break;
      Mode md = damped_mode(sp, i, mass, m_, r_.nodes, omega_);
      if (!md.stable) {
        r_.warnings.push_back("unstable lateral mode at " + fmt(md.frequency_hz) + " Hz (" +
                              fmt(md.frequency_hz * 60.0 / o_.speed_rpm) +
                              " x running speed, damping ratio " + fmt(md.damping_ratio) +
                              "): oil whirl/whip at " + fmt(o_.speed_rpm) + " rpm");
      }
      p.modes.push_back(std::move(md));
    }
  }

  void torsional() {
    ModeProblem& p = r_.torsional;
    p.description = "torsion, undamped: free spin DOFs, driven elements clamped";
    const TorsionSystem s = torsion_system(m_, {});
    p.num_dof = static_cast<int>(s.inertia.size());
    if (p.num_dof == 0) {
      p.description += "; no free-spin element (the drive prescribes every spin)";
      p.fe_check = "no torsional DOF";
      return;
    }
    const LinearModes lm = linear_modes(s.k, s.inertia, {});
    p.num_rigid_body = lm.num_rigid_body;
    std::vector<double> fe;
    bool torsional_shaft = false;
    for (const ShaftDesc& sh : scene_.shafts) torsional_shaft |= sh.torsion;
    if (o_.fe_check && torsional_shaft) fe = fe_torsion(scene_, m_);
    p.fe_check = !o_.fe_check        ? "not requested"
                 : !torsional_shaft  ? "no torsional shaft: the DEM model is the FE model"
                 : "mode of the same rank (ascending)";
    const int nt = m_.num_translational_dof;
    for (int i = 0; i < lm.num_modes() && i < o_.max_modes; ++i) {
      Eigen::VectorXd shape = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(r_.nodes.size()));
      for (std::size_t nn = 0; nn < r_.nodes.size(); ++nn) {
        const int d = m_.spin_dof[r_.nodes[nn].element];
        if (d >= 0) shape[static_cast<Eigen::Index>(nn)] = lm.shapes(d - nt, i);
      }
      Mode md = real_mode(lm.omega[i] / kTwoPi, lm.rigid_body[i], "torsion", shape);
      if (i < static_cast<int>(fe.size())) md.fe_check_hz = fe[static_cast<std::size_t>(i)];
      p.modes.push_back(std::move(md));
    }
  }

  void spans() {
    std::vector<bool> support(m_.num_elements, false);
    for (int e = 0; e < m_.num_elements; ++e) support[e] = m_.dof[e] < 0;
    for (const SupportSpring& sp : m_.supports) support[sp.element] = true;
    for (const Bearing& b : m_.bearings) support[b.journal] = true;
    const int num_scene_elements = static_cast<int>(scene_.elements.size());
    for (const ShaftOperator& op : m_.shafts) {
      ShaftSpans out;
      out.shaft = op.name;
      const std::vector<double>& z = op.beam.positions();
      const int nn = static_cast<int>(op.nodes.size());
      std::vector<int> sup, loads;
      for (int k = 0; k < nn; ++k) {
        if (support[op.nodes[k]]) sup.push_back(k);
      }
      for (int k = 0; k < nn; ++k) {
        if (!support[op.nodes[k]] && op.nodes[k] < num_scene_elements) loads.push_back(k);
      }
      // A span without a station gets its node nearest mid-span as load point (paper Fig. 6).
      for (std::size_t s = 1; s < sup.size(); ++s) {
        const int a = sup[s - 1], b = sup[s];
        bool loaded = false;
        for (int k : loads) loaded |= k > a && k < b;
        if (loaded || b - a < 2) continue;
        const double mid = 0.5 * (z[a] + z[b]);
        int best = a + 1;
        for (int k = a + 1; k < b; ++k) {
          if (std::abs(z[k] - mid) < std::abs(z[best] - mid)) best = k;
        }
        loads.push_back(best);
      }
      std::sort(loads.begin(), loads.end());
      for (int k : sup) {
        out.support_elements.push_back(op.nodes[k]);
        out.support_positions.push_back(z[k]);
      }
      for (int k : loads) {
        out.load_elements.push_back(op.nodes[k]);
        out.load_positions.push_back(z[k]);
        out.load_span.push_back(static_cast<int>(
            std::lower_bound(sup.begin(), sup.end(), k) - sup.begin()));
      }
      if (sup.size() < 2) {
        out.note = "fewer than two supports (bearing journals, fixed or spring-supported "
                   "stations): no continuous-beam reduction";
      } else if (loads.empty()) {
        out.note = "no load point: every node is a support";
      } else {
        out.note = "supports taken as rigid pins (bearing journals, fixed and spring-supported "
                   "stations); load points: the stations between them and the node nearest "
                   "mid-span of each span without one";
        out.reduction = reduce_spans(op.beam, sup, loads);
      }
      r_.spans.push_back(std::move(out));
    }
  }
};

}  // namespace

ModesReport analyse_modes(const Scene& scene, const Model& model, const ModesOptions& options) {
  return Analysis(scene, model, options).run();
}

}  // namespace rotordem::core
