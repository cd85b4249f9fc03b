// How compile() turns a ShaftDesc into DEM nodes (core/model/compile.cc, expand_shafts): the mesh
// around stations, the generated nodes' start and spin, shafts sharing an element (hinged
// coupling) or joined by links (flexible coupling), and the warnings an engineer needs.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/model/compile.h"
#include "core/study/modes.h"
#include "tests/shaft/multispan_scenes.h"

namespace rotordem::test {
namespace {

// Interpolated start positions are sums of two products of the inputs.
constexpr double kRounding = 1e-15;
// A flexible coupling of stiffness k approaches the hinge with a relative frequency error of
// about (shaft stiffness)/k: 1e-6 for the stiffness used below.
constexpr double kStiffCoupling = 1e-5;
// Modes of one discrete system computed twice.
constexpr double kSameSystem = 1e-9;

core::ElementDesc disk(const std::string& name, core::SupportKind kind = core::SupportKind::free,
                       double mass = 1.0) {
  core::ElementDesc e;
  e.name = name;
  e.radius = 0.02;
  e.mass = mass;
  e.support.kind = kind;
  return e;
}

core::ShaftSegmentDesc segment(double length, int divisions, double d = 0.04) {
  core::ShaftSegmentDesc g;
  g.length = length;
  g.outer_diameter = d;
  g.divisions = divisions;
  return g;
}

std::vector<double> intervals(const core::Model& m) {
  const std::vector<double>& z = m.shafts.at(0).beam.positions();
  std::vector<double> out;
  for (std::size_t k = 1; k < z.size(); ++k) out.push_back(z[k] - z[k - 1]);
  return out;
}

bool has_warning(const core::CompileResult& r, const std::string& pointer, const std::string& text) {
  for (const core::CompileIssue& w : r.warnings) {
    if (w.pointer == pointer && w.message.find(text) != std::string::npos) return true;
  }
  return false;
}

bool has_error(const core::CompileResult& r, const std::string& pointer, const std::string& text) {
  for (const core::CompileIssue& e : r.errors) {
    if (e.pointer == pointer && e.message.find(text) != std::string::npos) return true;
  }
  return false;
}

core::Scene one_shaft(std::vector<core::ShaftStationDesc> stations, std::vector<core::ShaftSegmentDesc> segments) {
  core::Scene s;
  s.name = "s";
  for (const core::ShaftStationDesc& st : stations) {
    s.elements.push_back(disk(st.element, st.element.rfind("pin", 0) == 0 ? core::SupportKind::fixed
                                                                           : core::SupportKind::free));
  }
  core::ShaftDesc sh;
  sh.name = "shaft";
  sh.segments = std::move(segments);
  sh.stations = std::move(stations);
  s.shafts = {sh};
  return s;
}

// A station next to a division point leaves no sliver: the pieces between the segment's
// ends and its stations are divided evenly, `divisions` per segment in proportion.
TEST(ShaftCompile, StationsNeverLeaveSlivers) {
  const core::Scene s = one_shaft({{"pin0", 0.0}, {"disk", 0.101}, {"pin1", 1.0}}, {segment(1.0, 10)});
  const core::CompileResult r = core::compile(s);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.warnings.empty());
  const std::vector<double> l = intervals(*r.model);
  ASSERT_EQ(l.size(), 10u);  // [0, 0.101] in 1 piece, [0.101, 1] in 9
  EXPECT_GT(*std::min_element(l.begin(), l.end()), 0.099);
  EXPECT_LT(*std::max_element(l.begin(), l.end()), 0.1011);
  // Without stations inside a segment: exactly `divisions` equal intervals, the stations on
  // division points reuse them (no node is added or lost).
  const core::Scene even =
      one_shaft({{"pin0", 0.0}, {"disk", 0.15}, {"pin1", 0.3}}, {segment(0.3, 4)});
  EXPECT_EQ(intervals(*core::compile(even).model).size(), 4u);
}

TEST(ShaftCompile, ShortIntervalsForcedByGeometryAreReported) {
  // A disk 1 mm from a shoulder (segment boundary): the geometry imposes the interval.
  const core::Scene s = one_shaft({{"pin0", 0.0}, {"disk", 0.401}, {"pin1", 1.0}},
                                  {segment(0.4, 4), segment(0.6, 6, 0.05)});
  const core::CompileResult r = core::compile(s);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(has_warning(r, "/shafts/0", "limits the automatic time step"));
}

TEST(ShaftCompile, GeneratedNodesStartOnTheStationsLine) {
  core::Scene s = one_shaft({{"a", 0.2}, {"b", 1.2}}, {segment(1.4, 7)});
  s.elements[0].initial_position = {1e-5, -1e-4};
  s.elements[0].initial_velocity = {0.0, 2e-3};
  s.elements[1].initial_position = {3e-5, -3e-4};
  s.elements[1].initial_velocity = {0.0, 6e-3};
  const core::CompileResult r = core::compile(s);
  ASSERT_TRUE(r.ok());
  const core::Model& m = *r.model;
  const core::ShaftOperator& op = m.shafts.at(0);
  for (std::size_t k = 0; k < op.nodes.size(); ++k) {
    const int e = op.nodes[k];
    const double z = op.beam.positions()[k];
    const double t = std::clamp((z - 0.2) / 1.0, 0.0, 1.0);
    const int d = m.dof[e];
    EXPECT_NEAR(m.q0[d], 1e-5 + t * 2e-5, kRounding) << z;
    EXPECT_NEAR(m.q0[d + 1], -1e-4 - t * 2e-4, kRounding) << z;
    EXPECT_NEAR(m.v0[d + 1], 2e-3 + t * 4e-3, kRounding) << z;
  }
}

TEST(ShaftCompile, GeneratedNodesSpinWithTheShaft) {
  core::Scene s = one_shaft({{"pin0", 0.0}, {"pin1", 1.0}}, {segment(1.0, 4)});
  auto node_spin = [](const core::Scene& scene) {
    const core::CompileResult r = core::compile(scene);
    EXPECT_TRUE(r.ok());
    return r.model->spin[r.model->element_index("shaft/node0")];
  };
  EXPECT_EQ(node_spin(s), core::SpinMode::none);
  s.elements[0].spin = core::SpinMode::driven;
  EXPECT_EQ(node_spin(s), core::SpinMode::driven);  // a contact on it sees the shaft speed
  s.elements[1].spin = core::SpinMode::free;
  s.elements[1].polar_inertia = 0.01;
  s.shafts[0].torsion = true;
  EXPECT_EQ(node_spin(s), core::SpinMode::free);
}

TEST(ShaftCompile, ShaftsShareOnlyEndElements) {
  core::Scene s = one_shaft({{"pin0", 0.0}, {"mid", 0.5}, {"pin1", 1.0}}, {segment(1.0, 4)});
  core::ShaftDesc second = s.shafts[0];
  second.name = "second";
  second.stations = {{"pin1", 0.0}, {"mid", 0.5}};
  s.shafts.push_back(second);
  core::CompileResult r = core::compile(s);
  EXPECT_TRUE(has_error(r, "/shafts/1/stations/1/element", "two shafts can share only an end"));
  s.shafts[1].stations = {{"pin1", 0.0}};  // the end of both: a hinged coupling
  s.elements.push_back(disk("far", core::SupportKind::fixed));
  s.shafts[1].stations.push_back({"far", 1.0});
  r = core::compile(s);
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0].message);
}

TEST(ShaftCompile, UnheldShaftIsReported) {
  const core::Scene s = one_shaft({{"a", 0.0}, {"b", 1.0}}, {segment(1.0, 4)});
  const core::CompileResult r = core::compile(s);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(has_warning(r, "/shafts/0", "is held at 0 node(s)"));
  const core::Scene held = one_shaft({{"pin0", 0.0}, {"pin1", 1.0}}, {segment(1.0, 4)});
  EXPECT_TRUE(core::compile(held).warnings.empty());
}

// Two spans on three pins: as one shaft (continuous), as two shafts sharing the middle pin
// (hinged coupling: two simply supported spans, lambda = pi twice), and hinged above a free
// coupling element carried by a stiff bending link (flexible coupling -> the hinge).
TEST(ShaftCompile, CouplingsBetweenShafts) {
  const double l = 0.8;
  auto lowest = [](const core::Scene& scene, int count) {
    core::ModesOptions o;
    o.max_modes = count;
    const core::ModesReport r = core::analyse_modes(scene, *compile_scene(scene), o);
    std::vector<double> f;
    for (const core::Mode& m : r.lateral.modes) f.push_back(m.frequency_hz);
    return f;
  };
  core::Scene continuous =
      one_shaft({{"pin0", 0.0}, {"pin1", l}, {"pin2", 2 * l}}, {segment(l, 8), segment(l, 8)});
  core::Scene hinged = one_shaft({{"pin0", 0.0}, {"pin1", l}}, {segment(l, 8)});
  hinged.elements.push_back(disk("pin2", core::SupportKind::fixed));
  core::ShaftDesc right = hinged.shafts[0];
  right.name = "right";
  right.stations = {{"pin1", 0.0}, {"pin2", l}};
  hinged.shafts.push_back(right);
  const std::vector<double> fc = lowest(continuous, 2), fh = lowest(hinged, 2);
  // Continuous: lambda = pi, 3.9266; hinged: both spans simply supported, lambda = pi twice.
  EXPECT_NEAR(fh[0], fc[0], kSameSystem * fc[0]);
  EXPECT_NEAR(fh[1], fh[0], kSameSystem * fh[0]);
  EXPECT_GT(fc[1], 1.5 * fc[0]);

  // A hinge on a free coupling: shaft A pin0-pin1 with an overhang to coupling "ca", shaft B
  // from "cb" over pin2-pin3; hinged = "ca" shared, flexible = a bending link ca-cb.
  const double c = 0.2;
  core::Scene shared = one_shaft({{"pin0", 0.0}, {"pin1", l}, {"ca", l + c}},
                                 {segment(l, 8), segment(c, 2)});
  for (const char* name : {"pin2", "pin3"}) shared.elements.push_back(disk(name, core::SupportKind::fixed));
  core::ShaftDesc b;
  b.name = "b";
  b.segments = {segment(c, 2), segment(l, 8)};
  b.stations = {{"ca", 0.0}, {"pin2", c}, {"pin3", c + l}};
  shared.shafts.push_back(b);
  core::Scene flexible = shared;
  flexible.elements.push_back(disk("cb"));
  flexible.shafts[1].stations[0].element = "cb";
  const double shaft_k = 2.1e11 * std::numbers::pi * std::pow(0.04, 4) / 64 / (c * c * c);
  flexible.bending_links.push_back({"ca", "cb", 1e6 * shaft_k, 0.0, false});
  // The same coupling mass in both: "ca" alone carries both overhangs' share when shared.
  flexible.elements[flexible.elements.size() - 1].mass = 0.5;
  for (core::ElementDesc& e : flexible.elements) {
    if (e.name == "ca") e.mass = 0.5;
  }
  const std::vector<double> f_shared = lowest(shared, 4), f_flex = lowest(flexible, 4);
  ASSERT_EQ(f_shared.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_NEAR(f_flex[k], f_shared[k], kStiffCoupling * f_shared[k]) << k;
  }
}

}  // namespace
}  // namespace rotordem::test
