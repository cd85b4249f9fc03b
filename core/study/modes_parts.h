// The pieces of analyse_modes() (core/study/modes.h), one file per responsibility:
//   modes_assembly.cc     the linear lateral system (K, C, b, M) from the Model's supports, links
//                         and shafts; the journals-pinned reduction; the oil films linearised at
//                         a state (film_coefficients, core/forces/oil_film.h) and added to K, C
//   modes_equilibrium.cc  the static equilibrium under gravity with the nonlinear films
//   modes_damped.cc       the damped eigenproblem (state space) and the classification of its
//                         eigenvalues (rigid, overdamped, oscillating), each oscillating one
//                         labelled as a Mode (frequency, damping, stability, whirl, shape)
//   modes.cc              the FE check, torsion, spans and the report (the output)
// Internal to the core: nothing here is part of the library's interface.
#pragma once

#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/model/model.h"
#include "core/study/modes.h"

namespace rotordem::core::modes_detail {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Central-difference step of the film linearisation, relative to the clearance (the film
// force is smooth inside eps < 1: truncation ~h^2, rounding ~1e-16/h, both ~1e-10 here).
inline constexpr double kFilmStep = 1e-6;
// Newton for the static equilibrium keeps every journal inside this eccentricity.
inline constexpr double kMaxNewtonEccentricity = 0.98;
inline constexpr int kMaxNewtonIterations = 100;
inline constexpr int kMaxLineSearchHalvings = 60;
// Converged when the residual force is this small relative to the largest static load.
inline constexpr double kNewtonForceTolerance = 1e-11;
// An eigenvalue s of the damped problem is real (an overdamped motion) when |Im s| is below
// this fraction of |s|; it is a rigid-body motion when |s| is below this fraction of the
// largest |s| squared-root scale (see modes_damped.cc).
inline constexpr double kRealEigenvalue = 1e-9;

std::string fmt(double x, int digits = 6);

// ---- assembly (modes_assembly.cc) ----
int tdof(const Model& m, int e, int dir);  // translational DOF of element e, -1 if fixed
double element_position(const Model& m, int e, int dir, const Eigen::VectorXd& q);

// A linear spring s between DOF ia (or, if -1, a point held at pa) and DOF ib (pb):
// the force on a is -s (u_a - u_b); fixed ends go into b.
void add_spring(Eigen::MatrixXd& k, Eigen::VectorXd* b, int ia, double pa, int ib, double pb,
                double s);

// The linear lateral system on the Model's translational DOFs: f = -K q - C v + b.
struct LateralSystem {
  Eigen::MatrixXd k, c;
  Eigen::VectorXd b;     // support anchors, fixed shaft nodes, bending links to fixed elements
  Eigen::VectorXd mass;  // per DOF [kg]
};
LateralSystem lateral_system(const Model& m, bool with_shafts);

// Per-element elastic force of the supports, links and shafts for element displacements u
// (one direction): what lateral_system's K and b express, element by element.
Eigen::VectorXd element_forces(const Model& m, int dir, const Eigen::VectorXd& u);

// Constraints: oil-film journals pinned to their housings at rest.
struct Reduction {
  std::vector<int> map;     // per translational DOF: reduced index, -1 when held to ground
  std::vector<int> parity;  // per reduced index: its direction (0: x, 1: y)
  int size = 0;
};
Reduction pin_journals(const Model& m, bool pin);
Eigen::MatrixXd reduce_matrix(const Eigen::MatrixXd& a, const Reduction& r);
Eigen::VectorXd reduce_vector(const Eigen::VectorXd& a, const Reduction& r);

// The reduced indices of one direction, ascending, and the inverse map.
struct DirectionIndex {
  std::vector<int> reduced;       // sub index -> reduced index
  std::vector<int> sub_of;        // reduced index -> sub index (-1: other direction)
};
DirectionIndex direction_index(const Reduction& r, int dir);
Eigen::MatrixXd sub_matrix(const Eigen::MatrixXd& a, const std::vector<int>& idx);
Eigen::VectorXd sub_vector(const Eigen::VectorXd& a, const std::vector<int>& idx);

// Scales a real shape so that its largest component is +1.
Eigen::VectorXd unit_shape(Eigen::VectorXd v);

// Oil films at speed omega [rad/s] (every spinning element at omega).
double spin_rate_at(const Model& m, int e, double omega);
struct FilmState {
  double dx, dy, eps;  // [m] journal minus housing centre, [-] e/C
};
FilmState film_state(const Model& m, const Bearing& b, const Eigen::VectorXd& q);
Vec2 film_force(const Model& m, const Bearing& b, double dx, double dy, double dvx, double dvy,
                double omega);
// dF/d(dx, dy) (position = true) or dF/d(dvx, dvy) at rest, by central differences.
Eigen::Matrix2d film_derivative(const Model& m, const Bearing& b, double dx, double dy,
                                double omega, bool position);
// Adds a relative 2x2 block G (force on the journal per unit journal-minus-housing motion,
// sign: f = -G u) to a translational matrix.
void add_relative_block(const Model& m, const Bearing& b, const Eigen::Matrix2d& g,
                        Eigen::MatrixXd& k);
// Every bearing's film linearised at the translational state q (at rest relative to its
// housing), its 8 coefficients added to k and c; one BearingLinearisation per bearing.
std::vector<BearingLinearisation> linearise_films(const Model& m, const Eigen::VectorXd& q,
                                                  double omega, Eigen::MatrixXd& k,
                                                  Eigen::MatrixXd& c);

// ---- equilibrium (modes_equilibrium.cc) ----
// Newton on b - K q + F_film(q) = 0 from the journals-pinned solution with each journal
// moved to where its film alone carries the pin's reaction. Throws std::runtime_error naming
// the speed when there is none (speed_rpm only for the message).
Eigen::VectorXd static_equilibrium(const Model& m, const LateralSystem& s, double omega,
                                   double speed_rpm);

// ---- eigen-solve and classification (modes_damped.cc) ----
// Eigenvalues s and vectors of the first-order form of M x'' + C x' + K x = 0, with the
// eigenvalues sorted into rigid-body (s ~ 0), overdamped (real) and oscillating (Im s > 0,
// ascending), the last as indices into s.
struct DampedSpectrum {
  Eigen::VectorXcd s;
  Eigen::MatrixXcd vectors;
  int num_rigid_body = 0;
  int num_overdamped = 0;
  std::vector<Eigen::Index> oscillating;
};
DampedSpectrum solve_damped(const Eigen::MatrixXd& k, const Eigen::MatrixXd& c,
                            const Eigen::VectorXd& mass);
// The oscillating eigenpair i as a Mode: damped frequency, damping ratio, stability, whirl
// direction against the spin at omega (the modal angular momentum), complex shapes per node
// scaled by their largest component.
Mode damped_mode(const DampedSpectrum& sp, Eigen::Index i, const Eigen::VectorXd& mass,
                 const Model& m, const std::vector<ModeNode>& nodes, double omega);

}  // namespace rotordem::core::modes_detail
