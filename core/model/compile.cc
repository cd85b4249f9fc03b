// compile(): Scene -> Model. See core/model/compile.h.
//
// Order: expand continuous shafts into beam nodes (extra elements, lumped shaft mass, torsion
// links), index names, lay out the DOFs, then compile each interaction with its derived
// constants: each interaction kind's compile step lives in its module's file (core/forces/*.cc,
// on the shared CompileContext of core/model/compile_context.h); the shafts are compiled here. Every check appends to the error list and compilation continues, so that a user
// sees all problems at once; the Model is only built when there are none.
#include "core/model/compile.h"

#include "core/model/compile_context.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

namespace rotordem::core {

int Model::element_index(const std::string& element_name) const {
  for (int e = 0; e < num_elements; ++e) {
    if (element_names[e] == element_name) return e;
  }
  return -1;
}

namespace {

constexpr double kPi = std::numbers::pi;
// Two shaft stations closer than this [m] are one node.
constexpr double kStationMergeDistance = 1e-9;
// A shaft interval shorter than this fraction of the shaft's median interval is worth a
// warning: its stiffness EI/L^3 sets the automatic step (1/20: up to a 400 times smaller step,
// dt ~ L^2 on the node masses).
constexpr double kShortIntervalFraction = 0.05;

using detail::CompileContext;
using detail::fmt;
using detail::ptr;

struct Compiler : CompileContext {
  Compiler(const Scene& s, Model* m) : CompileContext(s, m) {}

  void index_elements() {
    for (std::size_t i = 0; i < elements.size(); ++i) {
      const ElementDesc& e = elements[i];
      if (e.name.empty()) {
        error(element_pointer[i] + "/name", "element name must not be empty");
        continue;
      }
      if (!index.emplace(e.name, static_cast<int>(i)).second) {
        error(element_pointer[i] + "/name", "duplicate element name \"" + e.name + "\"");
      }
    }
  }

  // Runs after expand_shafts(): masses include the lumped shaft mass.
  void check_elements() {
    for (std::size_t i = scene.elements.size(); i < elements.size(); ++i) {
      if (!(elements[i].mass > 0.0)) {
        error(element_pointer[i], "shaft node \"" + elements[i].name +
                                      "\" has no mass: give its segment a density > 0");
      }
    }
    for (std::size_t i = 0; i < scene.elements.size(); ++i) {
      const ElementDesc& e = elements[i];
      const std::string& p = element_pointer[i];
      if (moving(static_cast<int>(i))) {
        finite_positive(e.mass, p + "/mass", "the mass of a moving (not fixed) element");
      } else {
        finite_nonnegative(e.mass, p + "/mass", "mass");
      }
      if (e.spin == SpinMode::free) {
        finite_positive(e.polar_inertia, p + "/polar_inertia",
                        "the polar inertia of a free-spin element");
      } else {
        finite_nonnegative(e.polar_inertia, p + "/polar_inertia", "polar_inertia");
      }
      finite_positive(e.radius, p + "/radius", "radius");
      finite_positive(e.youngs_modulus, p + "/youngs_modulus", "youngs_modulus");
      if (!(e.poisson_ratio > 0.0 && e.poisson_ratio < 0.5)) {
        error(p + "/poisson_ratio", "poisson_ratio must be in (0, 0.5), got " + fmt(e.poisson_ratio));
      }
      finite_nonnegative(e.friction, p + "/friction", "friction");
      const SupportDesc& s = e.support;
      if (s.kind == SupportKind::spring) {
        finite_nonnegative(s.stiffness_x, p + "/support/stiffness_x", "stiffness_x");
        finite_nonnegative(s.stiffness_y, p + "/support/stiffness_y", "stiffness_y");
        finite_nonnegative(s.damping_x, p + "/support/damping_x", "damping_x");
        finite_nonnegative(s.damping_y, p + "/support/damping_y", "damping_y");
      }
      for (int k = 0; k < 2; ++k) {
        if (!std::isfinite(e.initial_position[k]) || !std::isfinite(e.initial_velocity[k])) {
          error(p + (std::isfinite(e.initial_position[k]) ? "/initial_velocity/" : "/initial_position/") +
                    std::to_string(k),
                "must be a finite number");
        }
      }
      if (!moving(static_cast<int>(i)) &&
          (e.initial_velocity[0] != 0.0 || e.initial_velocity[1] != 0.0)) {
        error(p + "/initial_velocity", "a fixed element cannot have an initial velocity");
      }
      if (e.initial_spin_rate && e.spin != SpinMode::free) {
        error(p + "/initial_spin_rate", "only a free-spin element takes an initial_spin_rate");
      }
      if (e.initial_spin_rate && !std::isfinite(*e.initial_spin_rate)) {
        error(p + "/initial_spin_rate", "must be a finite number");
      }
    }
  }

  // ---- continuous shafts -> beam nodes (paper §3) ----
  //
  // A shaft is described as an engineer describes one: consecutive segments (length, outer and
  // bore diameter, E, G, density) from axial position 0, and stations: the DEM elements it
  // carries at axial positions (journals, disks, seal lands, coupling halves). Supports are not
  // a shaft property: a station is held by what the scene says about its element (a bearing to
  // a housing, a support spring, a fixed support), so the beam itself is free-free and its
  // ends are moment-free. expand_shafts() makes the beam nodes:
  //   * every station element is a node;
  //   * nodes are generated at every segment boundary (EI is uniform between two nodes) and
  //     inside every segment: the pieces between the segment's ends and the stations inside it
  //     are cut into equal intervals, `divisions` over the segment in proportion to length and
  //     at least one per piece. A station thus never leaves a sliver next to a division point
  //     (the stable step scales with the shortest interval squared); a short interval the
  //     geometry imposes (a station next to a shoulder) is reported as a warning;
  //   * the shaft's mass and polar inertia are lumped onto the nodes, half of each interval to
  //     each end (all mass at the nodes, as in the DEM model; the slopes are massless);
  //   * torsion = true adds a torsion link GJ/L per interval.
  // Generated nodes ("SHAFT/nodeK") start on the straight line through the initial positions
  // and velocities of their neighbouring stations, and spin with the shaft (free with torsion,
  // else driven when a station is driven), so that a contact placed on one sees the surface
  // speed of the shaft.
  // compile_shafts() turns each shaft into a ShaftBeam over its nodes: the three-moment
  // equations with settlement at every node, which is the exact static condensation of the
  // beam onto its nodes (core/model/shaft_beam.h). Nothing is reduced to single spans at run time;
  // the paper's per-span equivalent stiffness and equivalent loads are reported quantities
  // (core/model/shaft_reduction.h, `rotordem modes`).
  // Couplings: an element may be an end station of two shafts (a hinged coupling: common
  // deflection and spin, no bending moment carried across); a flexible coupling is a bending
  // link and a torsion link between the end elements of two shafts; a rigid coupling is one
  // shaft with both rotors' segments.
  struct ShaftNode {
    double position;  // [m]
    int element;      // index into `elements`
  };
  std::vector<std::vector<ShaftNode>> shaft_nodes;
  std::vector<std::vector<double>> shaft_ei;
  struct ShaftMembership {
    std::size_t shaft;
    bool end;  // first or last node of that shaft
  };
  std::map<int, ShaftMembership> shaft_of_element;  // station elements already on a shaft

  void expand_shafts() {
    shaft_nodes.resize(scene.shafts.size());
    shaft_ei.resize(scene.shafts.size());
    for (std::size_t si = 0; si < scene.shafts.size(); ++si) {
      const ShaftDesc& sh = scene.shafts[si];
      const std::string sp = ptr("/shafts", si);
      if (sh.name.empty()) error(sp + "/name", "shaft name must not be empty");
      if (sh.segments.empty()) {
        error(sp + "/segments", "a shaft needs at least one segment");
        continue;
      }
      bool ok = true;
      std::vector<double> bounds{0.0};
      for (std::size_t k = 0; k < sh.segments.size(); ++k) {
        const ShaftSegmentDesc& g = sh.segments[k];
        const std::string gp = ptr(sp + "/segments", k);
        ok &= finite_positive(g.length, gp + "/length", "segment length");
        ok &= finite_positive(g.outer_diameter, gp + "/outer_diameter", "outer_diameter");
        ok &= finite_nonnegative(g.inner_diameter, gp + "/inner_diameter", "inner_diameter");
        if (g.inner_diameter >= g.outer_diameter) {
          error(gp + "/inner_diameter", "inner_diameter must be < outer_diameter (" +
                                            fmt(g.outer_diameter) + "), got " + fmt(g.inner_diameter));
          ok = false;
        }
        ok &= finite_positive(g.youngs_modulus, gp + "/youngs_modulus", "youngs_modulus");
        ok &= finite_positive(g.shear_modulus, gp + "/shear_modulus", "shear_modulus");
        ok &= finite_nonnegative(g.density, gp + "/density", "density");
        if (g.divisions < 1) {
          error(gp + "/divisions", "divisions must be >= 1, got " + std::to_string(g.divisions));
          ok = false;
        }
        bounds.push_back(bounds.back() + g.length);
      }
      finite_nonnegative(sh.stiffness_proportional_damping, sp + "/stiffness_proportional_damping",
                         "stiffness_proportional_damping");
      finite_nonnegative(sh.torsion_damping, sp + "/torsion_damping", "torsion_damping");
      if (sh.stations.empty()) error(sp + "/stations", "a shaft needs at least one station");
      if (!ok) continue;
      const double total = bounds.back();

      // Station elements (must exist among the scene's elements).
      std::vector<ShaftNode> nodes;
      std::map<int, std::string> station_pointer;
      for (std::size_t k = 0; k < sh.stations.size(); ++k) {
        const ShaftStationDesc& st = sh.stations[k];
        const std::string stp = ptr(sp + "/stations", k);
        const int e = lookup(st.element, stp + "/element");
        if (!std::isfinite(st.position) || st.position < 0.0 || st.position > total + kStationMergeDistance) {
          error(stp + "/position", "position must be within the shaft [0, " + fmt(total) +
                                       "] m, got " + fmt(st.position));
          continue;
        }
        if (e < 0) continue;
        if (!station_pointer.emplace(e, stp).second) {
          error(stp + "/element", "element \"" + st.element + "\" is placed on this shaft twice");
          continue;
        }
        if (elements[e].shape != ElementShape::disk) {
          error(stp + "/element", "a shaft station must be a disk element");
          continue;
        }
        nodes.push_back({st.position, e});
      }
      std::sort(nodes.begin(), nodes.end(),
                [](const ShaftNode& a, const ShaftNode& b) { return a.position < b.position; });
      for (std::size_t k = 1; k < nodes.size(); ++k) {
        if (nodes[k].position - nodes[k - 1].position < kStationMergeDistance) {
          error(sp + "/stations", "elements \"" + elements[nodes[k - 1].element].name + "\" and \"" +
                                      elements[nodes[k].element].name +
                                      "\" sit at the same axial position");
        }
      }
      const std::vector<ShaftNode> stations = nodes;
      std::vector<double> station_z;
      bool driven_station = false;
      for (const ShaftNode& nd : stations) {
        station_z.push_back(nd.position);
        driven_station |= elements[nd.element].spin == SpinMode::driven;
      }
      const SpinMode node_spin = sh.torsion        ? SpinMode::free
                                 : driven_station ? SpinMode::driven
                                                  : SpinMode::none;
      int generated = 0;
      for (double z : shaft_mesh(sh, bounds, station_z)) {
        ElementDesc node;
        node.name = sh.name + "/node" + std::to_string(generated++);
        node.shape = ElementShape::disk;
        const std::size_t seg = segment_of(bounds, z);
        node.radius = 0.5 * sh.segments[seg].outer_diameter;
        node.youngs_modulus = sh.segments[seg].youngs_modulus;
        node.spin = node_spin;
        node.mass = 0.0;
        interpolate_start(stations, z, &node);
        elements.push_back(node);
        element_pointer.push_back(sp);
        nodes.push_back({z, static_cast<int>(elements.size()) - 1});
      }
      std::sort(nodes.begin(), nodes.end(),
                [](const ShaftNode& a, const ShaftNode& b) { return a.position < b.position; });
      if (nodes.size() < 2) {
        error(sp, "a shaft needs at least two nodes");
        continue;
      }
      check_shared_stations(si, nodes, station_pointer);
      // Interval properties, lumped masses and polar inertias (half of each interval to each
      // end), torsion links.
      std::vector<double> ei;
      for (std::size_t k = 1; k < nodes.size(); ++k) {
        const double z0 = nodes[k - 1].position, z1 = nodes[k].position;
        const ShaftSegmentDesc& g = sh.segments[segment_of(bounds, 0.5 * (z0 + z1))];
        const double l = z1 - z0;
        const double d4 = std::pow(g.outer_diameter, 4) - std::pow(g.inner_diameter, 4);
        const double area = 0.25 * kPi * (g.outer_diameter * g.outer_diameter -
                                          g.inner_diameter * g.inner_diameter);
        const double second_moment = kPi * d4 / 64.0;  // [m^4]
        const double polar_moment = kPi * d4 / 32.0;    // [m^4]
        ei.push_back(g.youngs_modulus * second_moment);
        const double half_mass = 0.5 * g.density * area * l;
        const double half_polar = 0.5 * g.density * polar_moment * l;
        for (int end : {nodes[k - 1].element, nodes[k].element}) {
          elements[end].mass += half_mass;
          elements[end].polar_inertia += half_polar;
        }
        if (sh.torsion) {
          const double kt = g.shear_modulus * polar_moment / l;
          shaft_torsion.push_back({elements[nodes[k - 1].element].name,
                                   elements[nodes[k].element].name, kt, sh.torsion_damping * kt});
        }
      }
      warn_short_interval(sp, nodes);
      shaft_nodes[si] = nodes;
      shaft_ei[si] = ei;
      if (sh.torsion) {
        for (const ShaftNode& nd : nodes) {
          if (elements[nd.element].spin == SpinMode::none) {
            error(element_pointer[nd.element] + "/spin",
                  "element \"" + elements[nd.element].name +
                      "\" is on a torsional shaft and must spin (driven or free)");
          }
        }
      }
    }
  }

  // Positions of the generated nodes of one shaft (ascending): every segment boundary and the
  // division points, none within kStationMergeDistance of a station (`stations` ascending).
  static std::vector<double> shaft_mesh(const ShaftDesc& sh, const std::vector<double>& bounds,
                                        const std::vector<double>& stations) {
    std::vector<double> points;
    for (std::size_t k = 0; k < sh.segments.size(); ++k) {
      const double a = bounds[k], b = bounds[k + 1];
      std::vector<double> cuts{a};
      for (double z : stations) {
        if (z > a + kStationMergeDistance && z < b - kStationMergeDistance) cuts.push_back(z);
      }
      cuts.push_back(b);
      // A massless segment (density 0) is not divided: its division points would be nodes
      // without mass, and the beam's condensation onto the interval ends is exact anyway.
      const int divisions = sh.segments[k].density > 0.0 ? sh.segments[k].divisions : 1;
      const double per_length = divisions / (b - a);  // intervals per metre
      points.push_back(a);
      for (std::size_t j = 0; j + 1 < cuts.size(); ++j) {
        const double p = cuts[j], q = cuts[j + 1];
        const int pieces = std::max(1, static_cast<int>(std::lround(per_length * (q - p))));
        for (int i = 1; i < pieces; ++i) points.push_back(p + (q - p) * i / pieces);
      }
    }
    points.push_back(bounds.back());
    std::vector<double> out;
    for (double z : points) {
      const auto near = std::lower_bound(stations.begin(), stations.end(), z - kStationMergeDistance);
      if (near != stations.end() && *near < z + kStationMergeDistance) continue;  // a station
      if (!out.empty() && z - out.back() < kStationMergeDistance) continue;        // duplicate
      out.push_back(z);
    }
    return out;
  }

  // Initial position and velocity of a generated node at z: linear between the neighbouring
  // stations, those of the nearest station beyond the first or last one.
  void interpolate_start(const std::vector<ShaftNode>& stations, double z, ElementDesc* node) const {
    if (stations.empty()) return;
    const auto upper = std::upper_bound(
        stations.begin(), stations.end(), z,
        [](double value, const ShaftNode& s) { return value < s.position; });
    const ElementDesc& lo = elements[(upper == stations.begin() ? upper : upper - 1)->element];
    const ElementDesc& hi = elements[(upper == stations.end() ? upper - 1 : upper)->element];
    double t = 0.0;
    if (upper != stations.begin() && upper != stations.end()) {
      t = (z - (upper - 1)->position) / (upper->position - (upper - 1)->position);
    }
    for (int k = 0; k < 2; ++k) {
      node->initial_position[k] = lo.initial_position[k] + t * (hi.initial_position[k] - lo.initial_position[k]);
      node->initial_velocity[k] = lo.initial_velocity[k] + t * (hi.initial_velocity[k] - lo.initial_velocity[k]);
    }
  }

  // Two shafts may share an element only as an end node of both (a hinged coupling).
  void check_shared_stations(std::size_t si, const std::vector<ShaftNode>& nodes,
                             const std::map<int, std::string>& station_pointer) {
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const auto st = station_pointer.find(nodes[k].element);
      if (st == station_pointer.end()) continue;  // generated
      const bool end = k == 0 || k + 1 == nodes.size();
      const auto [it, inserted] = shaft_of_element.emplace(st->first, ShaftMembership{si, end});
      if (inserted) continue;
      if (!(end && it->second.end)) {
        error(st->second + "/element",
              "element \"" + elements[st->first].name + "\" is already on shaft \"" +
                  scene.shafts[it->second.shaft].name +
                  "\": two shafts can share only an end element of both (a hinged coupling); "
                  "couple them flexibly with a bending and a torsion link between end elements");
      }
    }
  }

  // The shortest interval sets the shaft's highest frequency (stiffness ~ EI/L^3 on the
  // node masses) and so the automatic time step: worth a word when the geometry forces one.
  void warn_short_interval(const std::string& sp, const std::vector<ShaftNode>& nodes) {
    std::vector<double> lengths;
    for (std::size_t k = 1; k < nodes.size(); ++k) lengths.push_back(nodes[k].position - nodes[k - 1].position);
    std::vector<double> sorted = lengths;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                     sorted.end());
    const double median = sorted[sorted.size() / 2];
    const auto shortest = std::min_element(lengths.begin(), lengths.end());
    if (*shortest >= kShortIntervalFraction * median) return;
    const std::size_t k = static_cast<std::size_t>(shortest - lengths.begin());
    warning(sp, "the interval of " + fmt(*shortest) + " m between \"" +
                    elements[nodes[k].element].name + "\" and \"" +
                    elements[nodes[k + 1].element].name + "\" is " + fmt(median / *shortest) +
                    " times shorter than the median interval (" + fmt(median) +
                    " m): it limits the automatic time step (stiffness ~ EI/L^3)");
  }

  static std::size_t segment_of(const std::vector<double>& bounds, double z) {
    for (std::size_t k = 1; k < bounds.size(); ++k) {
      if (z <= bounds[k]) return k - 1;
    }
    return bounds.size() - 2;
  }

  // Rigid bending links join elements into one body: union-find over the links.
  std::vector<int> body;  // representative element of each element's body
  int find(int e) { return body[e] == e ? e : body[e] = find(body[e]); }

  void rigid_bodies() {
    body.resize(elements.size());
    for (std::size_t e = 0; e < elements.size(); ++e) body[e] = static_cast<int>(e);
    for (std::size_t i = 0; i < scene.bending_links.size(); ++i) {
      const BendingLinkDesc& l = scene.bending_links[i];
      if (!l.rigid) continue;
      auto a = index.find(l.a), b = index.find(l.b);
      if (a == index.end() || b == index.end() || a->second == b->second) continue;  // reported later
      const int ra = find(a->second), rb = find(b->second);
      if (ra == rb) continue;
      body[std::max(ra, rb)] = std::min(ra, rb);
    }
    for (std::size_t e = 0; e < elements.size(); ++e) {
      const int r = find(static_cast<int>(e));
      if (r == static_cast<int>(e)) continue;
      const ElementDesc& a = elements[r];
      const ElementDesc& b = elements[e];
      if (a.support.kind != SupportKind::free || b.support.kind != SupportKind::free) {
        error(element_pointer[e] + "/support",
              "\"" + b.name + "\" is rigidly linked to \"" + a.name +
                  "\": a rigid body's elements must all be free (put a support spring on a "
                  "flexible link instead)");
      }
      if (a.initial_position != b.initial_position || a.initial_velocity != b.initial_velocity) {
        error(element_pointer[e] + "/initial_position",
              "\"" + b.name + "\" is rigidly linked to \"" + a.name +
                  "\" and must start at the same position and velocity");
      }
    }
  }

  void layout() {
    Model& m = *model;
    m.num_elements = static_cast<int>(elements.size());
    int next = 0;
    for (std::size_t i = 0; i < elements.size(); ++i) {
      const ElementDesc& e = elements[i];
      m.element_names.push_back(e.name);
      m.shape.push_back(e.shape);
      m.spin.push_back(e.spin);
      m.mass.push_back(e.mass);
      m.polar_inertia.push_back(e.polar_inertia);
      m.radius.push_back(e.radius);
      m.rest_position.push_back(e.initial_position);
      const int r = body.empty() ? static_cast<int>(i) : find(static_cast<int>(i));
      if (e.support.kind == SupportKind::fixed) {
        m.dof.push_back(-1);
      } else if (r != static_cast<int>(i)) {
        m.dof.push_back(m.dof[r]);  // same body as an earlier element
      } else {
        m.dof.push_back(next);
        next += 2;
      }
    }
    m.num_translational_dof = next;
    for (const ElementDesc& e : elements) {
      if (e.spin == SpinMode::free) {
        m.spin_dof.push_back(next++);
      } else {
        m.spin_dof.push_back(-1);
      }
      m.has_driven |= e.spin == SpinMode::driven;
      m.has_free_spin |= e.spin == SpinMode::free;
    }
    m.num_dof = next;
    m.inv_inertia = Eigen::VectorXd::Zero(next);
    m.gravity_force = Eigen::VectorXd::Zero(next);
    m.dof_element.assign(next, -1);
    m.q0 = Eigen::VectorXd::Zero(next);
    m.v0 = Eigen::VectorXd::Zero(next);
    std::vector<double> body_mass(next, 0.0);
    for (int e = 0; e < m.num_elements; ++e) {
      if (m.dof[e] >= 0) body_mass[m.dof[e]] += elements[e].mass;
    }
    for (int e = 0; e < m.num_elements; ++e) {
      const ElementDesc& d = elements[e];
      if (m.dof[e] >= 0 && m.dof_element[m.dof[e]] < 0) {
        const int i = m.dof[e];
        const double mass = body_mass[i];
        m.inv_inertia[i] = m.inv_inertia[i + 1] = mass > 0.0 ? 1.0 / mass : 0.0;
        m.gravity_force[i] = mass * scene.gravity[0];
        m.gravity_force[i + 1] = mass * scene.gravity[1];
        m.dof_element[i] = m.dof_element[i + 1] = e;
        m.q0[i] = d.initial_position[0];
        m.q0[i + 1] = d.initial_position[1];
        m.v0[i] = d.initial_velocity[0];
        m.v0[i + 1] = d.initial_velocity[1];
      }
      if (m.spin_dof[e] >= 0) {
        const int i = m.spin_dof[e];
        m.inv_inertia[i] = 1.0 / d.polar_inertia;
        m.dof_element[i] = e;
        if (d.initial_spin_rate) {
          m.v0[i] = *d.initial_spin_rate;
        } else {
          m.spin_rate_from_drive.push_back(i);
        }
      }
      if (d.support.kind == SupportKind::spring) {
        m.supports.push_back({e, d.initial_position, d.support.stiffness_x, d.support.stiffness_y,
                              d.support.damping_x, d.support.damping_y});
      }
    }
    if (m.num_dof == 0) error("/elements", "the scene has no degree of freedom: every element is fixed and none spins freely");
  }

  // Runs last: the shaft operators, and a warning for a shaft that nothing holds in bending at
  // two nodes (forgotten bearings make a shaft fall under gravity or swing as a rigid body).
  void compile_shafts() {
    Model& m = *model;
    std::vector<bool> held(elements.size(), false);
    for (int e = 0; e < m.num_elements; ++e) held[e] = m.dof[e] < 0;
    for (const SupportSpring& s : m.supports) held[s.element] = true;
    for (const Bearing& b : m.bearings) held[b.journal] = true;
    for (const BendingLink& l : m.bending) held[l.a] = held[l.b] = true;
    for (const auto& [e, membership] : shaft_of_element) {
      if (membership.end) held[e] = held[e] || shared_with_other_shaft(e, membership.shaft);
    }
    for (std::size_t si = 0; si < scene.shafts.size(); ++si) {
      if (shaft_nodes[si].size() < 2) continue;
      ShaftOperator op;
      op.name = scene.shafts[si].name;
      std::vector<double> positions;
      int num_held = 0;
      for (const ShaftNode& nd : shaft_nodes[si]) {
        op.nodes.push_back(nd.element);
        positions.push_back(nd.position);
        num_held += held[nd.element] ? 1 : 0;
      }
      if (num_held < 2) {
        warning(ptr("/shafts", si),
                "shaft \"" + op.name + "\" is held at " + std::to_string(num_held) +
                    " node(s) only (bearing journals, fixed or spring supports, links, shared "
                    "ends): it can move as a rigid body in bending");
      }
      op.beam = ShaftBeam(positions, shaft_ei[si]);
      op.beta = scene.shafts[si].stiffness_proportional_damping;
      m.max_shaft_nodes = std::max(m.max_shaft_nodes, static_cast<int>(op.nodes.size()));
      m.shafts.push_back(std::move(op));
    }
  }

  // Whether element e, an end station of shaft `first`, is also on another shaft.
  bool shared_with_other_shaft(int e, std::size_t first) const {
    for (std::size_t si = 0; si < shaft_nodes.size(); ++si) {
      if (si == first) continue;
      for (const ShaftNode& nd : shaft_nodes[si]) {
        if (nd.element == e) return true;
      }
    }
    return false;
  }

  void check_drive() {
    const DriveDesc& d = scene.drive;
    finite_nonnegative(d.speed_rpm, "/drive/speed_rpm", "speed_rpm");
    finite_nonnegative(d.run_up_from_rpm, "/drive/run_up_from_rpm", "run_up_from_rpm");
    finite_nonnegative(d.run_up_duration, "/drive/run_up_duration", "run_up_duration");
    for (int k = 0; k < 2; ++k) {
      if (!std::isfinite(scene.gravity[k])) {
        error("/gravity/" + std::to_string(k), "gravity must be finite");
      }
    }
  }
};

}  // namespace

CompileResult compile(const Scene& scene) {
  auto model = std::make_shared<Model>();
  Compiler c(scene, model.get());
  c.index_elements();
  c.expand_shafts();
  // Generated shaft nodes join the index (their names are unique by construction).
  for (std::size_t i = scene.elements.size(); i < c.elements.size(); ++i) {
    if (!c.index.emplace(c.elements[i].name, static_cast<int>(i)).second) {
      c.error(c.element_pointer[i], "generated node name \"" + c.elements[i].name +
                                        "\" collides with an element name");
    }
  }
  c.check_elements();
  c.check_drive();
  c.rigid_bodies();
  c.layout();
  c.compile_bending_links();  // core/forces/bending.cc
  c.compile_torsion_links();  // core/forces/torsion.cc
  c.compile_contacts();       // core/forces/hertz_contact.cc
  c.compile_bearings();       // core/forces/oil_film.cc
  c.compile_unbalances();     // core/forces/unbalance.cc
  c.compile_shafts();
  model->name = scene.name;
  model->gravity = scene.gravity;
  model->drive = scene.drive;
  if (c.result.errors.empty()) c.result.model = std::move(model);
  return std::move(c.result);
}

}  // namespace rotordem::core
