// Model: the compiled, immutable form of a Scene (MuJoCo's mjModel).
//
// Built only by compile() (core/model/compile.h). Everything derived is computed once here:
// effective Hertz constants, bearing prefactors, DOF layout, inverse masses, the shaft beam
// operators. Arrays are structure-of-arrays indexed by element / pair; the model holds only
// the interactions that exist (an empty vector costs nothing in the step).
//
// Invariants (checked by compile, asserted nowhere else):
//   * every index refers to an existing element; dof/spin_dof are -1 or valid indices into q;
//   * every moving DOF has a strictly positive inertia;
//   * contact and bearing constants are finite and positive.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/model/scene.h"
#include "core/model/shaft_beam.h"

namespace rotordem::core {

struct SupportSpring {
  int element = -1;
  Vec2 anchor{0.0, 0.0};                // [m]
  double kx = 0.0, ky = 0.0;            // [N/m]
  double cx = 0.0, cy = 0.0;            // [N s/m]
};

struct BendingLink {
  int a = -1, b = -1;
  double k = 0.0;  // K_E [N/m]
  double c = 0.0;  // C_E [N s/m]
};

struct TorsionLink {
  int a = -1, b = -1;
  double k = 0.0;  // K_G [N m/rad]
  double c = 0.0;  // C_G [N m s/rad]
};

// A compiled rub-impact pair (see core/forces/hertz_contact.h for the symbols).
struct ContactPair {
  int inner = -1, outer = -1;
  std::string name;
  NormalLaw law = NormalLaw::hertz;
  ContactDamping damping = ContactDamping::tsuji;
  double r_inner = 0.0, r_outer = 0.0;  // [m] disk radius, ring bore radius
  double gap = 0.0;                      // [m] r_outer - r_inner, radial clearance
  double effective_radius = 0.0;         // [m] R*
  double effective_modulus = 0.0;        // [Pa] E*
  double hertz_k = 0.0;                  // [N/m^1.5] 4/3 E* sqrt(R*)
  double linear_k = 0.0;                 // [N/m] k_r (linear law)
  double shear_factor = 0.0;             // [N/m^2] 8 G*: K_s = shear_factor * sqrt(R* S)
  double linear_ks = 0.0;                // [N/m] tangential stiffness (linear law)
  double effective_mass = 0.0;           // [kg] m* = m_i m_o / (m_i + m_o)
  double restitution = 1.0;              // [-]
  double zeta = 0.0;                     // [-] -ln e / sqrt(pi^2 + ln^2 e)
  double mu = 0.0;                       // [-] Coulomb coefficient
  bool tangential_spring = true;
  double max_penetration = 0.0;          // [m] beyond this the run is declared diverged
  int bearing = -1;                      // >= 0: the metal contact of that bearing
};

struct Bearing {
  int journal = -1, housing = -1;
  std::string name;
  BearingModel model = BearingModel::capone;
  double radius = 0.0;          // R [m]
  double length = 0.0;          // L [m]
  double clearance = 0.0;       // C [m]
  double viscosity = 0.0;       // mu [Pa s]
  double force_factor = 0.0;    // [N s] mu R L^3 / (4 C^2): F = omega * force_factor * f
  double couette_factor = 0.0;  // [N m s] 2 pi mu R^3 L / C
  double eps_max = 0.99;        // [-] film evaluated at min(eps, eps_max)
  int contact = -1;             // index of the metal contact pair (eps > 1)
};

struct Unbalance {
  int element = -1;
  double me = 0.0;     // [kg m] m_u * e
  double phase = 0.0;  // [rad]
  double cos_phase = 1.0, sin_phase = 0.0;
};

// A continuous shaft compiled to a beam operator over its nodes (paper §3).
struct ShaftOperator {
  std::string name;
  std::vector<int> nodes;   // element index of each beam node, in axial order
  ShaftBeam beam;           // three-moment operator on the nodal deflections
  double beta = 0.0;        // [s] stiffness-proportional damping
};

struct Model {
  std::string name;

  // ---- elements (structure of arrays, index e) ----
  int num_elements = 0;
  std::vector<std::string> element_names;
  std::vector<ElementShape> shape;
  std::vector<SpinMode> spin;
  std::vector<double> mass;           // [kg]
  std::vector<double> polar_inertia;  // [kg m^2]
  std::vector<double> radius;         // [m]
  std::vector<Vec2> rest_position;    // [m] anchor of fixed and spring-supported elements
  std::vector<int> dof;               // q index of x (y = dof + 1), -1 if fixed; elements of
                                      // one rigid body (rigid bending links) share it
  std::vector<int> spin_dof;          // q index of the spin angle, -1 unless spin == free

  // ---- generalized coordinates ----
  int num_dof = 0;
  int num_translational_dof = 0;      // q[0 .. num_translational_dof) are x/y pairs
  Eigen::VectorXd inv_inertia;        // 1/m or 1/I per DOF
  std::vector<int> dof_element;       // element owning each DOF
  Eigen::VectorXd gravity_force;      // m g per DOF (0 for spin DOFs), precomputed

  // ---- interactions (only those that exist) ----
  std::vector<SupportSpring> supports;
  std::vector<BendingLink> bending;
  std::vector<TorsionLink> torsion;
  std::vector<ContactPair> contacts;
  std::vector<Bearing> bearings;
  std::vector<Unbalance> unbalances;
  std::vector<ShaftOperator> shafts;
  Vec2 gravity{0.0, 0.0};             // [m/s^2]
  DriveDesc drive;                    // default speed and run-up (a run may override the speed)

  // ---- what the scene needs ----
  bool has_driven = false;            // some element follows the drive
  bool has_free_spin = false;         // some element has a spin DOF
  int max_shaft_nodes = 0;            // scratch size for the beam operators

  // ---- initial state (from the scene) ----
  Eigen::VectorXd q0, v0;
  std::vector<int> spin_rate_from_drive;  // spin DOFs that start at the drive speed

  int element_index(const std::string& name) const;  // -1 if unknown
};

}  // namespace rotordem::core
