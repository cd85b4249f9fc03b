#include "core/study/runup.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "core/model/workspace.h"
#include "core/run/integrators/integrator.h"
#include "core/run/simulate.h"
#include "core/run/stability.h"
#include "core/study/floquet.h"

namespace rotordem::core {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// An order is a bin of the window when order * window_revolutions is this close to an integer.
constexpr double kBinTolerance = 1e-9;
constexpr std::int64_t kCancelPollSteps = 1000;

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

struct Channel {
  int dof = 0;  // q index
  std::string name;
};

std::vector<Channel> channels_of(const Model& m, const RunupOptions& o) {
  std::vector<Channel> out;
  auto add = [&](int e) {
    out.push_back({m.dof[e], m.element_names[e] + ".x"});
    out.push_back({m.dof[e] + 1, m.element_names[e] + ".y"});
  };
  if (o.elements.empty()) {
    std::vector<int> seen;  // elements of one rigid body share their DOFs: one channel pair
    for (int e = 0; e < m.num_elements; ++e) {
      if (m.dof[e] < 0 || std::find(seen.begin(), seen.end(), m.dof[e]) != seen.end()) continue;
      seen.push_back(m.dof[e]);
      add(e);
    }
    return out;
  }
  for (const std::string& name : o.elements) add(m.element_index(name));
  return out;
}

// Cubic Hermite interpolation on [0, h] at s in [0, 1].
inline double hermite(double x0, double v0, double x1, double v1, double h, double s) {
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * x0 + (s3 - 2 * s2 + s) * h * v0 + (-2 * s3 + 3 * s2) * x1 +
         (s3 - s2) * h * v1;
}

double wrap_deg(double rad) {
  double d = rad * 180.0 / std::numbers::pi;
  if (d <= -180.0) d += 360.0;
  if (d > 180.0) d -= 360.0;
  return d;
}

void locate_peak(const std::vector<double>& speed, OrderTrack& t) {
  if (t.amplitude.empty()) return;
  const auto it = std::max_element(t.amplitude.begin(), t.amplitude.end());
  const std::size_t i = static_cast<std::size_t>(it - t.amplitude.begin());
  t.peak_amplitude = *it;
  t.peak_speed_rpm = speed[i];
  if (i == 0 || i + 1 >= t.amplitude.size()) return;
  // Parabola through (s_{i-1}, a_{i-1}), (s_i, a_i), (s_{i+1}, a_{i+1}).
  const double x0 = speed[i - 1], x1 = speed[i], x2 = speed[i + 1];
  const double y0 = t.amplitude[i - 1], y1 = t.amplitude[i], y2 = t.amplitude[i + 1];
  const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1);
  const double a = (d12 - d01) / (x2 - x0);
  if (!(a < 0.0)) return;
  const double b = d01 - a * (x0 + x1);
  const double xp = -b / (2 * a);
  if (!(xp > std::min(x0, x2) && xp < std::max(x0, x2))) return;
  t.peak_speed_rpm = xp;
  t.peak_amplitude = y1 + (xp - x1) * (d01 + a * (xp - x0));  // Newton form at xp
}

}  // namespace

const char* to_string(RunupResult::Status s) {
  switch (s) {
    case RunupResult::Status::completed:
      return "completed";
    case RunupResult::Status::diverged:
      return "diverged";
    case RunupResult::Status::cancelled:
      return "cancelled";
  }
  return "unknown";
}

void check_runup_options(const Model& m, const RunupOptions& o) {
  if (!(std::isfinite(o.from_rpm) && o.from_rpm > 0.0)) bad("from_rpm: expected a speed > 0 rpm");
  if (!(std::isfinite(o.to_rpm) && o.to_rpm > 0.0)) bad("to_rpm: expected a speed > 0 rpm");
  if (o.from_rpm == o.to_rpm) bad("to_rpm: must differ from from_rpm");
  if (!(std::isfinite(o.rate_rpm_per_s) && o.rate_rpm_per_s != 0.0)) {
    bad("rate_rpm_per_s: expected a non-zero acceleration in rpm/s");
  }
  if ((o.to_rpm - o.from_rpm) * o.rate_rpm_per_s < 0.0) {
    bad(o.to_rpm > o.from_rpm ? "rate_rpm_per_s: a run-up (to > from) needs a positive rate"
                              : "rate_rpm_per_s: a coast-down (to < from) needs a negative rate");
  }
  if (o.steps_per_revolution < 8) bad("steps_per_revolution: expected at least 8");
  if (o.settle_revolutions < 0) bad("settle_revolutions: expected >= 0");
  if (o.samples_per_revolution < 8) bad("samples_per_revolution: expected at least 8");
  if (o.window_revolutions < 1) bad("window_revolutions: expected at least 1");
  if (o.hop_revolutions < 1) bad("hop_revolutions: expected at least 1");
  if (!(o.safety_factor > 0.0 && o.safety_factor <= 1.0)) bad("safety_factor: expected (0, 1]");
  if (!(o.waterfall_max_order >= 0.0) ||
      o.waterfall_max_order > 0.5 * o.samples_per_revolution) {
    bad("waterfall_max_order: expected 0 .. samples_per_revolution / 2");
  }
  if (o.orders.empty()) bad("orders: expected at least one order");
  for (std::size_t i = 0; i < o.orders.size(); ++i) {
    const double k = o.orders[i];
    const std::string at = "orders/" + std::to_string(i);
    if (!(std::isfinite(k) && k >= 0.0)) bad(at + ": expected an order >= 0");
    if (k > 0.5 * o.samples_per_revolution) bad(at + ": above the Nyquist order samples_per_revolution / 2");
    const double bins = k * o.window_revolutions;
    if (std::fabs(bins - std::round(bins)) > kBinTolerance) {
      bad(at + ": order " + std::to_string(k) + " is not a multiple of 1 / window_revolutions (" +
          std::to_string(o.window_revolutions) + " revolutions per window)");
    }
  }
  for (std::size_t i = 0; i < o.elements.size(); ++i) {
    const int e = m.element_index(o.elements[i]);
    const std::string at = "elements/" + std::to_string(i);
    if (e < 0) bad(at + ": unknown element \"" + o.elements[i] + "\"");
    if (m.dof[e] < 0) bad(at + ": element \"" + o.elements[i] + "\" is fixed (it does not move)");
  }
  if (!m.has_driven) bad("scene: no element follows the drive (spin \"driven\"), nothing to run up");
  if (m.num_translational_dof == 0) bad("scene: no element moves laterally");
}

namespace {

// Stage 1. One step size for the ramp: the asked resolution at the top speed, within RK4's
// stability estimate at both ends (the film coefficients change with speed).
double ramp_step(const Model& m, const RunupOptions& o, double w_min, double w_max,
                 RunupResult& out) {
  double dt = kTwoPi / (w_max * o.steps_per_revolution);
  out.step_limited_by = "steps_per_revolution";
  for (const double w : {w_min, w_max}) {
    const StepLimits lim = estimate_step(m, w, o.safety_factor, IntegratorKind::rk4);
    if (lim.dt > 0.0 && lim.dt < dt) {
      dt = lim.dt;
      out.step_limited_by = lim.limited_by;
    }
  }
  return dt;
}

// Stage 2. Settles at the start speed, whole revolutions (the drive phase is 0 again at their
// end); false when that diverged.
bool settle_at_start(const Model& m, const RunupOptions& o, double w0, double dt, State& s) {
  RunConfig cfg;
  cfg.speed_rpm = o.from_rpm;
  s = initial_state(m, cfg);
  s.contacts.assign(m.contacts.size(), ContactHistory{});
  FloquetOptions settle;
  settle.integrator = IntegratorKind::rk4;
  settle.steps_per_revolution =
      std::max(o.steps_per_revolution, static_cast<int>(std::ceil(kTwoPi / (w0 * dt))));
  return o.settle_revolutions <= 0 ||
         advance_revolutions(m, o.from_rpm, o.settle_revolutions, settle, s);
}

// The ramp's channels sampled on the shaft angle (every 2 pi / samples_per_revolution).
struct AngleSamples {
  std::vector<std::vector<double>> x;  // channel-major
  std::vector<double> t;               // [s] time of each sample
};

std::string fault_reason(const Model& m, const Workspace& ws, double t_prev) {
  const double rpm = ws.drive.omega(t_prev) * 60.0 / kTwoPi;
  const std::string element =
      ws.fault_element >= 0 ? m.element_names[ws.fault_element] : std::string("?");
  return std::string(ws.fault == StepFault::penetration ? "contact penetration beyond "
                                                          "its bound"
                                                        : "non-finite state") +
         " at element \"" + element + "\", t = " + std::to_string(t_prev) + " s of the ramp, " +
         std::to_string(rpm) + " rpm; try more steps_per_revolution";
}

void refinement_warnings(const std::int64_t (&refined)[4], RunupResult& out) {
  if (refined[static_cast<int>(RefineReason::film)] > 0) {
    out.warnings.push_back("under-resolved: " +
                           std::to_string(refined[static_cast<int>(RefineReason::film)]) +
                           " steps had a film eccentricity beyond the RK4 stability bound of dt; "
                           "rerun with more steps_per_revolution");
  }
  if (refined[static_cast<int>(RefineReason::penetration)] +
          refined[static_cast<int>(RefineReason::impact)] > 0) {
    out.warnings.push_back(
        "under-resolved: " +
        std::to_string(refined[static_cast<int>(RefineReason::penetration)] +
                       refined[static_cast<int>(RefineReason::impact)]) +
        " steps had a contact penetration or impact not resolved by dt; rerun with more "
        "steps_per_revolution");
  }
}

// Stage 3. The ramp in fixed RK4 steps of dt; the channels are resampled on the shaft angle by
// cubic Hermite interpolation from the position and velocity at the step ends.
AngleSamples run_ramp(const Model& m, const RunupOptions& o, const RunupHooks& hooks,
                      const std::vector<Channel>& channels, double dt, State& s, Workspace& ws,
                      RunupResult& out) {
  const int nc = static_cast<int>(channels.size());
  const int spr = o.samples_per_revolution;
  const double dphi = kTwoPi / spr;
  const double total_phase = ws.drive.phase(out.ramp_time);
  const std::size_t expected = static_cast<std::size_t>(total_phase / dphi) + 2;
  AngleSamples a;
  a.x.resize(nc);
  for (auto& v : a.x) v.reserve(expected);
  a.t.reserve(expected);
  for (int c = 0; c < nc; ++c) a.x[c].push_back(s.q[channels[c].dof]);
  a.t.push_back(0.0);
  std::int64_t next_sample = 1;

  const std::int64_t num_steps = static_cast<std::int64_t>(std::ceil(out.ramp_time / dt));
  const std::int64_t progress_every = std::max<std::int64_t>(1, num_steps / 200);
  std::vector<double> q0(nc), v0(nc);
  std::int64_t refined[4] = {0, 0, 0, 0};
  for (std::int64_t i = 0; i < num_steps; ++i) {
    if (hooks.cancel && i % kCancelPollSteps == 0 && hooks.cancel->load()) {
      out.status = RunupResult::Status::cancelled;
      out.reason = "cancelled at " + std::to_string(ws.drive.omega(s.t) * 60.0 / kTwoPi) + " rpm";
      break;
    }
    if (hooks.progress && i % progress_every == 0) {
      hooks.progress(static_cast<double>(i) / static_cast<double>(num_steps));
    }
    const double t_prev = s.t;
    for (int c = 0; c < nc; ++c) {
      q0[c] = s.q[channels[c].dof];
      v0[c] = s.v[channels[c].dof];
    }
    if (!step(m, s, ws)) {
      out.status = RunupResult::Status::diverged;
      out.reason = fault_reason(m, ws, t_prev);
      break;
    }
    ++refined[static_cast<int>(ws.refine)];
    ws.refine = RefineReason::none;
    s.t = static_cast<double>(i + 1) * dt;  // no accumulated rounding in t
    ++out.steps;
    const double h = s.t - t_prev;
    const double phase_now = ws.drive.phase(s.t);
    while (static_cast<double>(next_sample) * dphi <= phase_now) {
      const double tau = ws.drive.time_of_phase(static_cast<double>(next_sample) * dphi);
      const double f = std::clamp((tau - t_prev) / h, 0.0, 1.0);
      for (int c = 0; c < nc; ++c) {
        const int d = channels[c].dof;
        a.x[c].push_back(hermite(q0[c], v0[c], s.q[d], s.v[d], h, f));
      }
      a.t.push_back(tau);
      ++next_sample;
    }
  }
  out.reached_rpm = ws.drive.omega(s.t) * 60.0 / kTwoPi;
  refinement_warnings(refined, out);
  return a;
}

// Stage 4. Order tracking: a Hann-windowed DFT of each window of window_revolutions, every
// hop_revolutions; an order k is the bin k * window_revolutions (exact in the angle domain).
void track_orders(const RunupOptions& o, const std::vector<Channel>& channels,
                  const DriveProfile& drive, const AngleSamples& a, RunupResult& out) {
  const int nc = static_cast<int>(channels.size());
  const int spr = o.samples_per_revolution;
  const int nwin = o.window_revolutions * spr;
  const int hop = o.hop_revolutions * spr;
  const std::size_t total = a.t.size();
  std::vector<double> hann(nwin);
  double sum_w = 0.0;
  for (int n = 0; n < nwin; ++n) {
    hann[n] = 0.5 * (1.0 - std::cos(kTwoPi * n / nwin));
    sum_w += hann[n];
  }
  // exp(-i 2 pi j n / nwin): bin j is the order j / window_revolutions.
  std::vector<std::complex<double>> twiddle(nwin);
  for (int n = 0; n < nwin; ++n) twiddle[n] = std::polar(1.0, -kTwoPi * n / nwin);
  const int num_bins = static_cast<int>(std::floor(o.waterfall_max_order * o.window_revolutions +
                                                   kBinTolerance)) + 1;
  for (int j = 0; j < num_bins; ++j) {
    out.waterfall_orders.push_back(static_cast<double>(j) / o.window_revolutions);
  }
  std::vector<int> order_bins;
  for (const double k : o.orders) {
    order_bins.push_back(static_cast<int>(std::lround(k * o.window_revolutions)));
  }
  for (int c = 0; c < nc; ++c) {
    for (const double k : o.orders) out.orders.push_back({channels[c].name, k, {}, {}, 0.0, 0.0});
  }
  auto bin = [&](const std::vector<double>& x, std::size_t start, int j) {
    std::complex<double> acc = 0.0;
    for (int n = 0; n < nwin; ++n) {
      acc += hann[n] * x[start + n] * twiddle[(static_cast<std::int64_t>(j) * n) % nwin];
    }
    // The window starts at angle 2 pi start / spr: the phase of bin j there.
    const double start_rev = static_cast<double>(start) / spr;
    acc *= std::polar(1.0, -kTwoPi * j * start_rev / o.window_revolutions);
    return acc * ((j == 0 ? 1.0 : 2.0) / sum_w);
  };
  for (std::size_t start = 0; start + nwin <= total; start += hop) {
    double t_mean = 0.0, w_mean = 0.0;
    for (int n = 0; n < nwin; ++n) {
      t_mean += a.t[start + n];
      w_mean += drive.omega(a.t[start + n]);
    }
    out.window_time.push_back(t_mean / nwin);
    out.window_speed_rpm.push_back(w_mean / nwin * 60.0 / kTwoPi);
    std::vector<std::vector<double>> spectra(nc, std::vector<double>(num_bins));
    for (int c = 0; c < nc; ++c) {
      for (int j = 0; j < num_bins; ++j) spectra[c][j] = std::abs(bin(a.x[c], start, j));
      for (std::size_t k = 0; k < o.orders.size(); ++k) {
        const std::complex<double> X = bin(a.x[c], start, order_bins[k]);
        OrderTrack& tr = out.orders[c * o.orders.size() + k];
        tr.amplitude.push_back(std::abs(X));
        tr.phase_deg.push_back(wrap_deg(std::arg(X)));
      }
    }
    out.waterfall.push_back(std::move(spectra));
  }
  for (OrderTrack& tr : out.orders) locate_peak(out.window_speed_rpm, tr);
}

}  // namespace

// The run-up as its stages: step size, settling, the ramp with angle sampling, order tracking.
RunupResult runup(const Model& m, const RunupOptions& o, const RunupHooks& hooks) {
  check_runup_options(m, o);
  const auto wall0 = std::chrono::steady_clock::now();
  RunupResult out;
  const std::vector<Channel> channels = channels_of(m, o);
  for (const Channel& c : channels) out.channels.push_back(c.name);

  const double w0 = rpm_to_rad_s(o.from_rpm), w1 = rpm_to_rad_s(o.to_rpm);
  const double w_max = std::max(w0, w1), w_min = std::min(w0, w1);
  const double alpha = rpm_to_rad_s(o.rate_rpm_per_s);  // [rad/s^2]
  out.ramp_time = (w1 - w0) / alpha;
  const double dt = ramp_step(m, o, w_min, w_max, out);
  out.dt = dt;

  State s;
  if (!settle_at_start(m, o, w0, dt, s)) {
    out.status = RunupResult::Status::diverged;
    out.reason = "diverged while settling at " + std::to_string(o.from_rpm) + " rpm";
    out.reached_rpm = o.from_rpm;
    return out;
  }

  Workspace ws(m);
  ws.drive.omega_start = w0;
  ws.drive.omega_run = w1;
  ws.drive.ramp_time = out.ramp_time;
  s.t = 0.0;
  s.step = 0;
  start_integration(m, IntegratorKind::rk4, dt, s, ws, false);
  const ResolutionBounds rb = resolution_bounds(m, w_max, dt, o.safety_factor, IntegratorKind::rk4);
  ws.film_eccentricity_bound = rb.film_eccentricity;
  ws.penetration_bound = rb.penetration;

  const AngleSamples samples = run_ramp(m, o, hooks, channels, dt, s, ws, out);
  track_orders(o, channels, ws.drive, samples, out);
  if (hooks.progress) hooks.progress(1.0);
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace rotordem::core
