// Linearised modes of a compiled Model (`rotordem modes`): lateral bending and torsion at rest,
// or lateral with the oil films linearised at the static equilibrium at a speed; the paper's
// span reduction of every shaft as reported quantities; an independent FE check.
//
// Lateral problem (x and y, SI units; q are the translational DOFs of the Model, f = -K q + b):
//   K = support springs (k_x, k_y to the anchor) + bending links K_E (both directions)
//     + every shaft operator's condensed stiffness ShaftBeam::stiffness_matrix() (the
//       three-moment equations with settlement at every node: exact static condensation),
//   M = the lumped DOF masses (elements, their share of the shaft, rigid bodies summed).
//   Fixed elements have no DOF (their shaft nodes act as rigid supports at the rest position).
//   Rub contacts carry no linear stiffness: they are open at rest (a contact closed by the
//   static deflection is reported as a warning). Shaft sections have no rotary inertia, so
//   there are no gyroscopic moments and x and y only couple through an oil film.
//   * At rest (speed_rpm = 0): an oil-film bearing has no stiffness without rotation, so its
//     journal is pinned to its housing (journal and housing DOFs merged; to ground when the
//     housing is fixed). x and y are then two undamped problems K phi = omega^2 M phi (one,
//     listed once, when they are identical).
//   * At speed (speed_rpm > 0): the static equilibrium under gravity with every journal
//     floating on its film (Newton on the full nonlinear film force of core/forces/oil_film.h,
//     all spinning elements at the speed, no unbalance) and the film's 8 coefficients
//     K_f = -dF/dx, C_f = -dF/dv there (central differences). The damped, non-symmetric
//     problem M q'' + C q' + K q = 0 (C: support and link dampers, beta K of the shafts, C_f)
//     gives complex eigenvalues s = -zeta omega_n +- i omega_d: frequency omega_d/(2 pi),
//     damping ratio zeta = -Re s/|s|, unstable when Re s > 0 (oil whirl/whip), and the whirl
//     direction of each mode relative to the spin (forward: same sense).
// Torsional problem: the free spin DOFs, K = torsion links (the shafts' GJ/L and the user's),
//   M = polar inertias; a driven element follows the drive, so it is a clamped end (the drive
//   is an infinite inertia); undamped.
// Span reduction (core/model/shaft_reduction.h, docs/physics.md §4.6): per shaft, its supports (bearing
//   journals, fixed and spring-supported stations, all taken as rigid pins) and its load
//   points (every station that is not a support, and the node nearest mid-span of a span
//   without one): support moments and reactions per unit load, flexibility F_ij, equivalent
//   stiffness k_eq,i = 1/F_ii and equivalent-load coefficients F_ij/F_ii. These are reported
//   quantities: the engine never reduces a shaft to single spans (it applies the exact
//   condensation at every step), so they describe, not approximate, the simulated rotor.
// FE check (undamped problems): the same system with every shaft replaced by Hermite beam
//   elements (torsion: linear rod elements) with the distributed, consistent mass of its
//   segments, each DEM interval cut into kFeSubdivisions elements; disks, journals, supports
//   and links as in the DEM model. It measures the lumped-mass discretisation of the DEM
//   model (the stiffness is exact in both), mode by mode.
//
// Dense, O(n^3), allocates and throws (std::invalid_argument for bad options,
// std::runtime_error when no static equilibrium exists): analysis code, not the step.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/model/model.h"
#include "core/model/scene.h"
#include "core/model/shaft_reduction.h"

namespace rotordem::core {

// FE elements per DEM interval in the FE check (Hermite cubics with consistent mass converge
// as h^4 in frequency: two per interval put the check's own error far below the DEM's).
inline constexpr int kFeSubdivisions = 2;

struct ModesOptions {
  double speed_rpm = 0.0;  // [rpm] > 0: films linearised at the equilibrium; 0: journals pinned
  int max_modes = 10;      // modes listed per problem (lowest first, rigid-body ones included)
  bool fe_check = true;    // solve the FE check of the undamped problems
};

// An element the mode shapes are given at: every element with a DOF or on a shaft.
struct ModeNode {
  int element = -1;
  std::string name;
  std::string shaft;             // empty if on no shaft
  double position = 0.0;         // [m] axial position on `shaft`
  double mass = 0.0;             // [kg] of its DOF (shaft share and rigid body included)
  double polar_inertia = 0.0;    // [kg m^2] of its spin DOF (0 without one)
};

struct Mode {
  double frequency_hz = 0.0;   // [Hz] natural (undamped) or damped natural frequency
  double damping_ratio = 0.0;  // [-] damped problem only
  bool rigid_body = false;
  bool stable = true;          // damped problem: Re s <= 0
  std::string direction;       // lateral undamped: "x", "y" or "x=y"; damped: "forward"/"backward"
  std::optional<double> fe_check_hz;  // [Hz] the FE check's mode of the same rank
  // Shape per ModeNode, scaled so that its largest component is 1 (torsion: rotation; lateral
  // undamped: the deflection along `direction`; damped: complex x and y).
  Eigen::VectorXcd shape_x, shape_y;
  Eigen::VectorXd shape;  // real shapes (undamped problems)
};

struct ModeProblem {
  std::string description;
  bool damped = false;
  int num_dof = 0;         // DOFs of the eigenproblem after constraints
  int num_rigid_body = 0;  // zero-frequency modes in the whole spectrum (damped problem: zero
                           // eigenvalues of the first-order system, two per free rigid motion)
  int num_overdamped = 0;  // real eigenvalues (damped problem)
  std::string fe_check;    // what the FE check solved, or why it did not run
  std::vector<Mode> modes; // the lowest max_modes
};

// An oil-film bearing linearised at the static equilibrium (speed_rpm > 0).
struct BearingLinearisation {
  std::string name;
  double eccentricity = 0.0;     // [-] e/C at the equilibrium
  double attitude_deg = 0.0;     // [deg] angle from the film force's opposite (the load) to the
                                 // journal's displacement, positive in the spin sense
  Vec2 offset{0.0, 0.0};         // [m] journal minus housing centre
  Vec2 force{0.0, 0.0};          // [N] film force on the journal
  Eigen::Matrix2d stiffness = Eigen::Matrix2d::Zero();  // [N/m] K_f = -dF/d(x, y)
  Eigen::Matrix2d damping = Eigen::Matrix2d::Zero();    // [N s/m] C_f = -dF/d(vx, vy)
};

struct ShaftSpans {
  std::string shaft;
  std::vector<int> support_elements, load_elements;  // element indices
  std::vector<double> support_positions, load_positions;  // [m]
  std::vector<int> load_span;    // span of each load: 0 left overhang, 1..S spans, S+1 right
  std::optional<SpanReduction> reduction;  // absent when fewer than two supports
  std::string note;              // how the supports were taken, or why nothing was reduced
};

struct ModesReport {
  double speed_rpm = 0.0;
  std::vector<ModeNode> nodes;
  ModeProblem lateral, torsional;
  std::vector<BearingLinearisation> bearings;  // speed_rpm > 0 only
  std::vector<Vec2> equilibrium;               // [m] per ModeNode, speed_rpm > 0 only
  std::vector<ShaftSpans> spans;
  std::vector<std::string> assumptions;
  std::vector<std::string> warnings;
};

// `scene` must be the scene `model` was compiled from (the FE check reads the shafts' mass
// per length from its segments).
ModesReport analyse_modes(const Scene& scene, const Model& model, const ModesOptions& options);

// Linear statics of one lateral direction (0: x, 1: y) with oil-film journals pinned to their
// housings: K w = b + P, P = `loads` (one per element, [N]; loads on fixed elements go
// straight to ground), b = support anchors and fixed-node positions, plus m g when
// `with_gravity`.
struct LateralStatics {
  Eigen::VectorXd deflection;  // [m] per element (the rest position of a fixed element)
  Eigen::VectorXd reaction;    // [N] per element: the force its support exerts on it (fixed
                               // element or pinned journal: the constraint; spring: the spring)
};
LateralStatics lateral_statics(const Model& model, int direction, const Eigen::VectorXd& loads,
                               bool with_gravity);

}  // namespace rotordem::core
