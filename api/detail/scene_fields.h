// Field tables of the scene document (core/model/scene.h): names, ranges, units, descriptions.
//
// Shape and range checks only: a field is judged on its own here; relations between fields and
// objects (names that must exist, a disk inside a ring, spin vs unbalance) belong to compile().
// Required are the fields whose C++ default is not a usable value (a radius of 0, a bearing
// without clearance, a link without ends); every other field takes its C++ default.
#pragma once

#include "api/detail/json_fields.h"
#include "core/model/scene.h"

namespace rotordem::api::detail {

inline constexpr std::string_view kDocumentDescription =
    "Free text about the document (readings, sources); not used by the simulation";

template <>
struct FieldsOf<core::SupportDesc> {
  static constexpr std::string_view kName = "Support";
  static constexpr std::string_view kDescription = "How an element's centre is held in x and y";
  template <class V, class S>
  static void visit(V& v, S& s) {
    v.field("kind", s.kind,
            {.description = "fixed: no translational DOF (ground); free: free in x and y; "
                            "spring: free, with a linear spring-damper to its initial position"});
    v.field("stiffness_x", s.stiffness_x,
            {.description = "Support spring stiffness along x (kind spring)",
             .unit = "N/m",
             .min = 0.0});
    v.field("stiffness_y", s.stiffness_y,
            {.description = "Support spring stiffness along y (kind spring)",
             .unit = "N/m",
             .min = 0.0});
    v.field("damping_x", s.damping_x,
            {.description = "Support damping along x (kind spring)", .unit = "N s/m", .min = 0.0});
    v.field("damping_y", s.damping_y,
            {.description = "Support damping along y (kind spring)", .unit = "N s/m", .min = 0.0});
  }
};

template <>
struct FieldsOf<core::ElementDesc> {
  static constexpr std::string_view kName = "Element";
  static constexpr std::string_view kDescription =
      "One DEM element (a disk of the paper): rotor, journal, case or bearing housing";
  template <class V, class E>
  static void visit(V& v, E& e) {
    v.field("name", e.name,
            {.description = "Unique element name, referenced by links, contacts, bearings, "
                            "unbalances and outputs (no '/' or ':')",
             .required = true,
             .name = true});
    v.field("shape", e.shape,
            {.description = "disk: a solid disk, `radius` is its outer radius (rotor, journal); "
                            "ring: a ring around a disk, `radius` is its bore (case, housing)"});
    v.field("mass", e.mass,
            {.description = "Mass (must be > 0 unless the support is fixed)",
             .unit = "kg",
             .min = 0.0});
    v.field("polar_inertia", e.polar_inertia,
            {.description = "Polar moment of inertia about the shaft axis (must be > 0 for "
                            "spin free)",
             .unit = "kg m^2",
             .min = 0.0});
    v.field("radius", e.radius,
            {.description = "Outer radius of a disk, bore (inner) radius of a ring",
             .unit = "m",
             .required = true,
             .min = 0.0,
             .exclusive_min = true});
    v.field("youngs_modulus", e.youngs_modulus,
            {.description = "Young's modulus of the surface (Hertz contact)",
             .unit = "Pa",
             .min = 0.0,
             .exclusive_min = true});
    v.field("poisson_ratio", e.poisson_ratio,
            {.description = "Poisson's ratio of the surface (Hertz contact)",
             .unit = "-",
             .min = 0.0,
             .exclusive_min = true,
             .max = 0.5,
             .exclusive_max = true});
    v.field("friction", e.friction,
            {.description = "Coulomb friction coefficient of the surface (a contact uses the "
                            "smaller of its two surfaces unless its law sets one)",
             .unit = "-",
             .min = 0.0});
    v.field("spin", e.spin,
            {.description = "none: does not spin (case, housing); driven: follows the drive "
                            "speed (no DOF); free: own spin DOF (torsion, friction, oil film)"});
    v.field("support", e.support,
            {.description = "How the centre is held; absent fields take their defaults"});
    v.field("initial_position", e.initial_position,
            {.description = "Centre [x, y] at t = 0 (rest position of fixed and spring "
                            "supports)",
             .unit = "m"});
    v.field("initial_velocity", e.initial_velocity,
            {.description = "Centre velocity [vx, vy] at t = 0", .unit = "m/s"});
    v.field("initial_spin_rate", e.initial_spin_rate,
            {.description = "Spin rate at t = 0 of a spin free element; absent: the drive "
                            "speed at t = 0",
             .unit = "rad/s"});
  }
};

template <>
struct FieldsOf<core::BendingLinkDesc> {
  static constexpr std::string_view kName = "BendingLink";
  static constexpr std::string_view kDescription =
      "Bending spring-damper K_E-C_E between the centres of two shaft elements (paper eq. "
      "27-29)";
  template <class V, class L>
  static void visit(V& v, L& l) {
    v.field("a", l.a, {.description = "First element", .required = true, .name = true});
    v.field("b", l.b, {.description = "Second element", .required = true, .name = true});
    v.field(
        "stiffness", l.stiffness,
        {.description = "Bending stiffness K_E (not used when rigid)", .unit = "N/m", .min = 0.0});
    v.field(
        "damping", l.damping,
        {.description = "Bending damping C_E (not used when rigid)", .unit = "N s/m", .min = 0.0});
    v.field("rigid", l.rigid,
            {.description = "The two elements move as one body in the plane (the limit "
                            "K_E -> infinity: a rigid rotor without a stiff spring)"});
  }
};

template <>
struct FieldsOf<core::TorsionLinkDesc> {
  static constexpr std::string_view kName = "TorsionLink";
  static constexpr std::string_view kDescription =
      "Torsion spring-damper K_G-C_G between the spins of two shaft elements (paper eq. 32)";
  template <class V, class L>
  static void visit(V& v, L& l) {
    v.field("a", l.a, {.description = "First element", .required = true, .name = true});
    v.field("b", l.b, {.description = "Second element", .required = true, .name = true});
    v.field("stiffness", l.stiffness,
            {.description = "Torsional stiffness K_G",
             .unit = "N m/rad",
             .required = true,
             .min = 0.0});
    v.field("damping", l.damping,
            {.description = "Torsional damping C_G", .unit = "N m s/rad", .min = 0.0});
  }
};

template <>
struct FieldsOf<core::ContactLawDesc> {
  static constexpr std::string_view kName = "ContactLaw";
  static constexpr std::string_view kDescription =
      "Parameters of a rub-impact contact (paper eq. 1-6, 17-26)";
  template <class V, class C>
  static void visit(V& v, C& c) {
    v.field("law", c.law,
            {.description = "Normal force law. hertz: F = 4/3 E* sqrt(R*) S^1.5 (paper eq. "
                            "1/18); linear: F = k_r S"});
    v.field("linear_stiffness", c.linear_stiffness,
            {.description = "Contact stiffness k_r of the linear law (must be > 0 when law is "
                            "linear)",
             .unit = "N/m",
             .min = 0.0});
    v.field("restitution", c.restitution,
            {.description = "Coefficient of restitution xi of eq. (6)",
             .unit = "-",
             .min = 0.0,
             .exclusive_min = true,
             .max = 1.0});
    v.field("damping", c.damping,
            {.description = "Normal dashpot from the restitution. tsuji: C = 2 sqrt(5/6) zeta "
                            "sqrt(m* S_n), gives the restitution exactly; paper: C_n of eq. (6)"});
    v.field("friction", c.friction,
            {.description = "Coulomb coefficient mu of the pair; -1: the smaller of the two "
                            "surfaces' coefficients (eq. 24)",
             .unit = "-",
             .min = 0.0,
             .sentinel = -1.0});
    v.field("effective_radius", c.effective_radius,
            {.description = "Effective radius R* override; 0: conformal internal contact from "
                            "the two radii",
             .unit = "m",
             .min = 0.0});
    v.field("tangential_spring", c.tangential_spring,
            {.description = "Incremental tangential spring K_s of eq. (5) with a Coulomb "
                            "slider; false: pure Coulomb sliding"});
  }
};

template <>
struct FieldsOf<core::ContactDesc> {
  static constexpr std::string_view kName = "Contact";
  static constexpr std::string_view kDescription =
      "A rub-impact pair: a disk `inner` inside a ring `outer` (paper eq. 17-26)";
  template <class V, class C>
  static void visit(V& v, C& c) {
    v.field("inner", c.inner,
            {.description = "The disk (e.g. the rotor)", .required = true, .name = true});
    v.field("outer", c.outer,
            {.description = "The ring around it (e.g. the case)", .required = true, .name = true});
    v.field("law", c.law, {.description = "Contact law; absent fields take their defaults"});
  }
};

template <>
struct FieldsOf<core::BearingDesc> {
  static constexpr std::string_view kName = "Bearing";
  static constexpr std::string_view kDescription =
      "A plain journal bearing (short-bearing oil film) between a journal disk and a housing";
  template <class V, class B>
  static void visit(V& v, B& b) {
    v.field("journal", b.journal,
            {.description = "The journal (a disk)", .required = true, .name = true});
    v.field("housing", b.housing,
            {.description = "The bearing housing (a ring)", .required = true, .name = true});
    v.field("model", b.model,
            {.description = "Oil-film force. capone: pi-film short bearing, Capone closed form "
                            "(Adiletta et al.); ocvirk_pi: fixed-arc pi-film Ocvirk forces; "
                            "full_film: 2-pi Sommerfeld short bearing (cross-checks only); "
                            "long_full_film: 2-pi Sommerfeld infinitely long bearing (L/D >= 2)"});
    v.field("length", b.length,
            {.description = "Axial bearing length L",
             .unit = "m",
             .required = true,
             .min = 0.0,
             .exclusive_min = true});
    v.field("diameter", b.diameter,
            {.description = "Journal diameter D",
             .unit = "m",
             .required = true,
             .min = 0.0,
             .exclusive_min = true});
    v.field("clearance", b.clearance,
            {.description = "Radial clearance C",
             .unit = "m",
             .required = true,
             .min = 0.0,
             .exclusive_min = true});
    v.field("viscosity", b.viscosity,
            {.description = "Dynamic oil viscosity mu",
             .unit = "Pa s",
             .required = true,
             .min = 0.0,
             .exclusive_min = true});
    v.field("supply_pressure", b.supply_pressure,
            {.description = "Oil supply pressure, recorded only (the short-bearing model does "
                            "not use it)",
             .unit = "Pa",
             .min = 0.0});
    v.field("max_film_eccentricity", b.max_film_eccentricity,
            {.description = "The film force is evaluated at min(eps, this) (eps = e/C)",
             .unit = "-",
             .min = 0.0,
             .exclusive_min = true,
             .max = 1.0,
             .exclusive_max = true});
    v.field("contact", b.contact,
            {.description = "Metal contact once the film breaks (eps > 1); absent fields take "
                            "their defaults"});
  }
};

template <>
struct FieldsOf<core::UnbalanceDesc> {
  static constexpr std::string_view kName = "Unbalance";
  static constexpr std::string_view kDescription =
      "Static unbalance: a mass at a radius and angle on a spinning element";
  template <class V, class U>
  static void visit(V& v, U& u) {
    v.field("element", u.element,
            {.description = "The spinning element carrying it", .required = true, .name = true});
    v.field("mass", u.mass,
            {.description = "Unbalance mass m_u", .unit = "kg", .required = true, .min = 0.0});
    v.field("eccentricity", u.eccentricity,
            {.description = "Radius r_u of the unbalance mass",
             .unit = "m",
             .required = true,
             .min = 0.0});
    v.field("phase", u.phase,
            {.description = "Angle from the element's spin reference", .unit = "rad"});
  }
};

template <>
struct FieldsOf<core::DriveDesc> {
  static constexpr std::string_view kName = "Drive";
  static constexpr std::string_view kDescription =
      "Spin speed of every spin driven element (counter-clockwise); a job's speeds override "
      "speed_rpm";
  template <class V, class D>
  static void visit(V& v, D& d) {
    v.field("speed_rpm", d.speed_rpm,
            {.description = "Steady drive speed", .unit = "rpm", .min = 0.0});
    v.field("run_up_from_rpm", d.run_up_from_rpm,
            {.description = "Speed at t = 0 when run_up_duration > 0", .unit = "rpm", .min = 0.0});
    v.field("run_up_duration", d.run_up_duration,
            {.description = "Duration of the linear ramp to speed_rpm; 0: start at speed",
             .unit = "s",
             .min = 0.0});
  }
};

template <>
struct FieldsOf<core::ShaftSegmentDesc> {
  static constexpr std::string_view kName = "ShaftSegment";
  static constexpr std::string_view kDescription =
      "A uniform (hollow) circular segment of a continuous shaft";
  template <class V, class S>
  static void visit(V& v, S& s) {
    v.field("length", s.length,
            {.description = "Segment length",
             .unit = "m",
             .required = true,
             .min = 0.0,
             .exclusive_min = true});
    v.field("outer_diameter", s.outer_diameter,
            {.description = "Outer diameter",
             .unit = "m",
             .required = true,
             .min = 0.0,
             .exclusive_min = true});
    v.field("inner_diameter", s.inner_diameter,
            {.description = "Bore diameter (0: solid; must be < outer_diameter)",
             .unit = "m",
             .min = 0.0});
    v.field("youngs_modulus", s.youngs_modulus,
            {.description = "Young's modulus E", .unit = "Pa", .min = 0.0, .exclusive_min = true});
    v.field("shear_modulus", s.shear_modulus,
            {.description = "Shear modulus G (torsion)",
             .unit = "Pa",
             .min = 0.0,
             .exclusive_min = true});
    v.field("density", s.density,
            {.description = "Material density", .unit = "kg/m^3", .min = 0.0});
    v.field("divisions", s.divisions,
            {.description = "Beam intervals in the segment; stations inside it are nodes too, "
                            "and the pieces between them share the divisions in proportion to "
                            "length (at least one each)",
             .unit = "-",
             .min = 1.0});
  }
};

template <>
struct FieldsOf<core::ShaftStationDesc> {
  static constexpr std::string_view kName = "ShaftStation";
  static constexpr std::string_view kDescription = "An element placed on a shaft";
  template <class V, class S>
  static void visit(V& v, S& s) {
    v.field("element", s.element,
            {.description = "The element (journal, disk) at this station",
             .required = true,
             .name = true});
    v.field("position", s.position,
            {.description = "Axial position from the shaft start",
             .unit = "m",
             .required = true,
             .min = 0.0});
  }
};

template <>
struct FieldsOf<core::ShaftDesc> {
  static constexpr std::string_view kName = "Shaft";
  static constexpr std::string_view kDescription =
      "A continuous shaft (paper section 3): an Euler-Bernoulli beam carrying DEM elements";
  template <class V, class S>
  static void visit(V& v, S& s) {
    v.field("name", s.name,
            {.description = "Unique shaft name (no '/' or ':')", .required = true, .name = true});
    v.field("segments", s.segments,
            {.description = "Consecutive segments from axial position 0",
             .required = true,
             .min_items = 1});
    v.field("stations", s.stations,
            {.description = "DEM elements on the shaft", .required = true, .min_items = 1});
    v.field("torsion", s.torsion,
            {.description = "Add torsion links GJ/L between consecutive nodes"});
    v.field(
        "stiffness_proportional_damping", s.stiffness_proportional_damping,
        {.description = "Bending damping beta: damping force = beta K v", .unit = "s", .min = 0.0});
    v.field("torsion_damping", s.torsion_damping,
            {.description = "Torsion damping beta of the torsion links", .unit = "s", .min = 0.0});
  }
};

template <>
struct FieldsOf<core::Scene> {
  static constexpr std::string_view kName = "Scene";
  static constexpr std::string_view kDescription =
      "A rotor system: DEM elements and their interactions (SI units; field names and "
      "defaults as in core/model/scene.h)";
  template <class V, class S>
  static void visit(V& v, S& s) {
    v.field("name", s.name, {.description = "Scene name", .required = true, .non_empty = true});
    v.field("description", s.description, {.description = kDocumentDescription});
    v.field("elements", s.elements,
            {.description = "The DEM elements", .required = true, .min_items = 1});
    v.field("bending_links", s.bending_links, {.description = "Bending spring-dampers"});
    v.field("torsion_links", s.torsion_links, {.description = "Torsion spring-dampers"});
    v.field("contacts", s.contacts, {.description = "Rub-impact pairs"});
    v.field("bearings", s.bearings, {.description = "Journal bearings"});
    v.field("unbalances", s.unbalances, {.description = "Static unbalances"});
    v.field("shafts", s.shafts, {.description = "Continuous shafts"});
    v.field("gravity", s.gravity,
            {.description = "Gravitational acceleration [gx, gy]", .unit = "m/s^2"});
    v.field("drive", s.drive,
            {.description = "Drive speed profile; absent fields take their defaults"});
  }
};

}  // namespace rotordem::api::detail
