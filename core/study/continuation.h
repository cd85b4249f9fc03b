// Pseudo-arclength continuation of the fixed points of a parameter-dependent map, with their
// Floquet multipliers and the bifurcations located along the branch.
//
// The engine sees only a map z -> P(z; p) on R^n (for a periodic orbit: the N-period
// stroboscopic map of an ODE, so a period-N orbit is a fixed point z = P(z; p)). The DEM model
// is one client (dem_speed_map(): the N-revolution map of core/study/floquet.h, p = speed in
// rpm); the tests add an ODE Jeffcott rotor with rub and a Duffing oscillator.
//
// Unknowns y = (z, u), u = p / parameter_scale. A point on the branch solves
//     G(y) = P(z; p) - z = 0,
// continued by a predictor y + h t along the unit tangent t (ker dG) and the corrector
//     [ P_z - I   P_u ] dy = - [ G(y)               ]
//     [      t^T      ]        [ t . (y - y_pred)   ]
// (Newton with the Jacobian from forward differences, one map evaluation per column: the DEM
// client has no variational equations, and the differences of a fixed-step RK4 map are
// accurate to ~sqrt(eps) in scaled units, ample for Newton and for multipliers at 1e-6).
// The pseudo-arclength condition passes turning points in p, so unstable orbits and the
// second branch after a fold are traced like stable ones.
//
// Multipliers mu = eig(P_z) at each converged point; the orbit is stable when all |mu| < 1.
// Test functions, evaluated at each point, whose sign change brackets a bifurcation:
//   fold (mu = +1, turning point):  t_u, the tangent's parameter component;
//   period doubling (mu = -1):      sign det(P_z + I) * min_i |1 + mu_i|;
//   Neimark-Sacker:                 the number of complex pairs with |mu| > 1 changes; located
//                                   on |mu| - 1 of the pair nearest the unit circle.
// A bracket is located by secant steps (bisection when the secant leaves the inner 80 % of the
// bracket) on the arclength from its left end, correcting each trial point onto the branch,
// until the arclength bracket times parameter_scale is below locate_tolerance (so p of the
// located point is within that tolerance of the zero of the test function).
#pragma once

#include <complex>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/model/model.h"
#include "core/study/floquet.h"

namespace rotordem::core {

struct PeriodicMap {
  int dimension = 0;
  // image = P(z; p). False (with a reason) when the map cannot be evaluated there: a diverged
  // step, or the orbit left the region where the map is smooth (grazing contact).
  std::function<bool(const Eigen::VectorXd& z, double p, Eigen::VectorXd& image,
                     std::string& reason)>
      apply;
};

struct ContinuationOptions {
  double p_min = 0.0, p_max = 0.0;  // the branch stops when p leaves [p_min, p_max]
  int direction = +1;               // initial sense of p
  double parameter_scale = 1.0;     // u = p / parameter_scale in the arclength norm
  double initial_step = 0.05;       // arclength in scaled units (z, u)
  double min_step = 1e-5;
  double max_step = 0.2;
  int max_points = 2000;
  int max_corrector_iterations = 8;
  double corrector_tolerance = 1e-9;  // max |P(z) - z|, scaled
  double difference_step = 1e-7;      // forward differences, scaled units
  double locate_tolerance = 0.01;     // [p units] on the located bifurcation parameter
  int max_locate_iterations = 60;
};

enum class BifurcationKind { fold, period_doubling, neimark_sacker };
const char* to_string(BifurcationKind k);

struct BranchPoint {
  double p = 0.0;
  Eigen::VectorXd z;
  std::vector<std::complex<double>> multipliers;  // sorted by decreasing modulus
  int num_unstable = 0;                           // |mu| > 1
  bool stable = false;
  double tangent_p = 0.0;  // dp/ds (scaled): its sign change is a fold
  int corrector_iterations = 0;
  double residual = 0.0;
};

struct BifurcationPoint {
  BifurcationKind kind = BifurcationKind::fold;
  double p = 0.0;
  double p_uncertainty = 0.0;  // bound on |p - p_true| from the final bracket
  BranchPoint point;           // the branch point at the located parameter
  int after_index = 0;         // between branch points after_index and after_index + 1
  bool located = false;        // false: bracket not refined to the tolerance (reason in note)
  std::string note;
};

struct Branch {
  std::vector<BranchPoint> points;
  std::vector<BifurcationPoint> bifurcations;
  std::string stop_reason;  // why the branch ends (range left, map failure, step too small...)
  bool reached_end = false; // p left [p_min, p_max]
  long map_evaluations = 0;
};

// Newton at fixed p from z0 (a point near a fixed point): the first branch point, or
// converged == false with a reason.
struct FixedPointResult {
  bool converged = false;
  std::string reason;
  BranchPoint point;
  Eigen::MatrixXd jacobian;  // P_z at the point
};
FixedPointResult correct_at_parameter(const PeriodicMap& map, const Eigen::VectorXd& z0, double p,
                                      const ContinuationOptions& options);

// Traces the branch through the fixed point near (z0, p0).
Branch continue_branch(const PeriodicMap& map, const Eigen::VectorXd& z0, double p0,
                       const ContinuationOptions& options);

// Branch switching at a period doubling `pd` of a branch of map_n (the N-period map): the
// period-2N branch born there, traced on map_2n (the 2N-period map, P_2N = P_N o P_N). On the
// 2N map the flip is a pitchfork; the new branch leaves the bifurcation point z* along the
// eigenvector v of P_z for the multiplier -1 with dp/ds = 0, so its first point solves
// P_2N(z) = z on the hyperplane v . (z - z*) = h (h = initial_step, halved until Newton
// converges) with the parameter free, and it is continued from there away from z* (positive
// along v) like any branch. points[0] is the bifurcation point (multipliers of P_z^2).
Branch switch_at_period_doubling(const PeriodicMap& map_n, const PeriodicMap& map_2n,
                                 const BifurcationPoint& pd, const ContinuationOptions& options);

// ---- the DEM client: the N-revolution map at speed p [rpm] ----
// z is the state at the section scaled as in floquet.h: positions by L (the first bearing's
// clearance, or options.length_scale), velocities by L omega_ref (omega_ref fixed: the scale
// must not move with the parameter). Spin DOFs are not supported (their angle is not periodic
// as a coordinate): the map reports that as its reason.
struct DemSpeedMap {
  PeriodicMap map;
  std::function<State(const Eigen::VectorXd& z)> unpack;
  std::function<Eigen::VectorXd(const State& s)> pack;
};
DemSpeedMap dem_speed_map(const Model& m, int revolutions, double reference_rpm,
                          const FloquetOptions& options);

// Per bearing: the largest eccentricity ratio |journal - housing| / C over the N-revolution
// orbit through `section` at `speed_rpm` (an orbit measure for the branch output); empty when
// the run fails.
std::vector<double> dem_orbit_peak_eccentricity(const Model& m, const State& section,
                                                double speed_rpm, int revolutions,
                                                const FloquetOptions& options);

}  // namespace rotordem::core
