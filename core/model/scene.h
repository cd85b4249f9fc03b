// Scene: the plain, user-level description of one rotor system (paper Fig. 1-2).
//
// A Scene is what the JSON parser in api/ produces and what compile() consumes. It is a dumb
// aggregate: names instead of indices, SI units everywhere, no derived constants. compile()
// (core/model/compile.h) is the only way to turn it into a simulation Model; all physical
// cross-checks live there. Field defaults here are the documented JSON defaults.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace rotordem::core {

using Vec2 = std::array<double, 2>;

// How an element's spin (rotation about the shaft axis z) is treated.
enum class SpinMode {
  none,    // does not spin (case, bearing housing)
  driven,  // spin prescribed by the drive speed profile (kinematic, no DOF)
  free,    // own spin DOF, driven by torsion links, friction and oil-film moments
};

// How an element's centre (x, y) is held.
enum class SupportKind {
  fixed,   // no translational DOF (ground)
  free,    // free in x and y
  spring,  // free, with a linear spring-damper to ground in x and y
};

enum class ElementShape {
  disk,  // solid disk: `radius` is its outer radius (rotor, journal)
  ring,  // ring around a disk: `radius` is its bore (inner) radius (case, seal, bearing)
};

struct SupportDesc {
  SupportKind kind = SupportKind::free;
  double stiffness_x = 0.0;  // [N/m]
  double stiffness_y = 0.0;  // [N/m]
  double damping_x = 0.0;    // [N s/m]
  double damping_y = 0.0;    // [N s/m]
};

// One DEM element (a "disk" of the paper: rotor, case, journal, bearing housing).
struct ElementDesc {
  std::string name;
  ElementShape shape = ElementShape::disk;
  double mass = 0.0;            // [kg]
  double polar_inertia = 0.0;   // [kg m^2] about the shaft axis
  double radius = 0.0;          // [m] outer radius (disk) or bore radius (ring)
  double youngs_modulus = 2.1e11;  // [Pa]
  double poisson_ratio = 0.3;   // [-]
  double friction = 0.0;        // [-] Coulomb coefficient of this surface
  SpinMode spin = SpinMode::none;
  SupportDesc support;
  Vec2 initial_position{0.0, 0.0};  // [m] centre at t = 0
  Vec2 initial_velocity{0.0, 0.0};  // [m/s]
  std::optional<double> initial_spin_rate;  // [rad/s] free-spin elements; default: drive at t = 0
};

// Bending spring-damper K_E-C_E between the centres of two shaft elements (paper eq. 27-29).
// With rigid = true the two elements move as one body in the plane (a rigid rotor: the
// limit K_E -> infinity without its stiffness); stiffness and damping are then not used.
struct BendingLinkDesc {
  std::string a, b;
  double stiffness = 0.0;  // K_E [N/m]
  double damping = 0.0;    // C_E [N s/m]
  bool rigid = false;
};

// Torsion spring-damper K_G-C_G between the spins of two shaft elements (paper eq. 32).
struct TorsionLinkDesc {
  std::string a, b;
  double stiffness = 0.0;  // K_G [N m/rad]
  double damping = 0.0;    // C_G [N m s/rad]
};

enum class NormalLaw {
  hertz,   // F = 4/3 E* sqrt(R*) S^{3/2} (paper eq. 1/18)
  linear,  // F = k_r S (classic rub literature, e.g. Chu & Zhang 1998)
};

// How the normal dashpot is derived from the restitution coefficient.
enum class ContactDamping {
  tsuji,  // C = 2 sqrt(5/6) zeta sqrt(m* S_n), S_n = dF/dS: gives the input restitution exactly
  paper,  // C_n of eq. (6) with K_n = F_n/S_n of eq. (2), recomputed each step
};

// The parameters of a rub-impact contact (rotor-case, or journal-bearing metal contact).
struct ContactLawDesc {
  NormalLaw law = NormalLaw::hertz;
  double linear_stiffness = 0.0;  // [N/m] k_r, used when law == linear
  double restitution = 0.5;       // [-] xi of eq. (6), in (0, 1]
  ContactDamping damping = ContactDamping::tsuji;
  double friction = -1.0;         // [-] mu; < 0 means "the smaller of the two surfaces" (eq. 24)
  double effective_radius = 0.0;  // [m] R* override; 0 means conformal internal contact
  bool tangential_spring = true;  // incremental K_s spring (eq. 5); false: pure Coulomb sliding
};

// A rub-impact pair: a disk `inner` inside a ring `outer` (paper eq. 17-26).
struct ContactDesc {
  std::string inner, outer;
  ContactLawDesc law;
};

enum class BearingModel {
  capone,     // pi-film short bearing, Capone closed form (used by Adiletta et al.)
  ocvirk_pi,  // fixed-arc pi-film Ocvirk forces (cross-check only)
  full_film,  // 2-pi Sommerfeld short bearing (cross-check only)
  long_full_film,  // 2-pi Sommerfeld infinitely long bearing (slender bearings, L/D >= 2)
};

// A plain journal bearing between a journal disk and a housing element.
struct BearingDesc {
  std::string journal, housing;
  BearingModel model = BearingModel::capone;
  double length = 0.0;           // L [m] axial bearing length
  double diameter = 0.0;         // D [m] journal diameter
  double clearance = 0.0;        // C [m] radial clearance
  double viscosity = 0.0;        // mu [Pa s] dynamic oil viscosity
  double supply_pressure = 0.0;  // [Pa] recorded; does not enter the short-bearing model
  double max_film_eccentricity = 0.99;  // [-] film force evaluated at min(eps, this)
  ContactLawDesc contact;        // metal contact once the film breaks (eps > 1)
};

// Static unbalance on an element: mass `mass` at radius `eccentricity`, angle `phase` from the
// element's spin reference.
struct UnbalanceDesc {
  std::string element;
  double mass = 0.0;          // [kg]
  double eccentricity = 0.0;  // [m]
  double phase = 0.0;         // [rad]
};

// Drive: spin speed of every `driven` element. A job's speed overrides speed_rpm.
struct DriveDesc {
  double speed_rpm = 0.0;         // [rpm] steady speed
  double run_up_from_rpm = 0.0;   // [rpm] speed at t = 0 when run_up_duration > 0
  double run_up_duration = 0.0;   // [s] linear ramp to speed_rpm; 0 = start at speed
};

// ---- Continuous shafts (paper §3): a beam along the axis carrying DEM elements ----

struct ShaftSegmentDesc {
  double length = 0.0;          // [m]
  double outer_diameter = 0.0;  // [m]
  double inner_diameter = 0.0;  // [m]
  double youngs_modulus = 2.1e11;  // [Pa]
  double shear_modulus = 8.0e10;   // [Pa]
  double density = 7850.0;         // [kg/m^3]
  int divisions = 1;            // beam nodes added inside the segment = divisions - 1
};

// An element placed on the shaft at an axial position measured from the shaft start.
struct ShaftStationDesc {
  std::string element;
  double position = 0.0;  // [m]
};

struct ShaftDesc {
  std::string name;
  std::vector<ShaftSegmentDesc> segments;  // consecutive, from position 0
  std::vector<ShaftStationDesc> stations;  // DEM elements on the shaft (journals, disks)
  bool torsion = false;                    // add torsion links GJ/L between consecutive nodes
  double stiffness_proportional_damping = 0.0;  // [s] beta: shaft damping force = beta K v
  double torsion_damping = 0.0;                 // [s] beta for the torsion links
};

struct Scene {
  std::string name;
  std::string description;  // free text, kept with the results
  std::vector<ElementDesc> elements;
  std::vector<BendingLinkDesc> bending_links;
  std::vector<TorsionLinkDesc> torsion_links;
  std::vector<ContactDesc> contacts;
  std::vector<BearingDesc> bearings;
  std::vector<UnbalanceDesc> unbalances;
  std::vector<ShaftDesc> shafts;
  Vec2 gravity{0.0, -9.81};  // [m/s^2]
  DriveDesc drive;
};

}  // namespace rotordem::core
