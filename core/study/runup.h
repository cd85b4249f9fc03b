// Run-up and coast-down: one transient through a speed range at a constant angular
// acceleration of the drive, with every nonlinearity of the scene (oil films, rub contacts) in
// the loop, and computed order tracking of the response.
//
// The run. The state first settles at the start speed (settle_revolutions at constant speed,
// so that the ramp starts on the attractor and not in the start-up transient), then the drive
// ramps linearly from from_rpm to to_rpm (core/model/drive.h: omega(t) = omega_0 + alpha t,
// alpha = rate; a coast-down is a negative rate, from > to). Fixed RK4 steps of one size for
// the whole ramp: dt = 2 pi / (omega_max * steps_per_revolution), and no larger than the RK4
// stability estimate (core/run/stability.h) at either end of the range. The unbalance sees the
// tangential term m_u e alpha of the acceleration (core/forces/unbalance.h).
//
// Order tracking (computed order tracking, Fyfe & Munck 1997): each channel (x and y of an
// element centre [m]) is resampled at samples_per_revolution equal increments of the shaft
// angle phi (the drive phase) by cubic Hermite interpolation between the step ends (RK4 gives
// position and velocity there, so the interpolation error is O(dt^4), far below the step's
// own), then cut into windows of window_revolutions revolutions, one every hop_revolutions.
// Per window and order k (k * window_revolutions an integer: the order is a bin of the
// window), with the periodic Hann window w_n over the N samples,
//     X_k = (2 / sum w) sum_n w_n x_n exp(-i k phi_n)     (X_0 = sum w x / sum w, the mean),
// so a stationary component x = A cos(k phi + theta) gives X_k = A e^{i theta} exactly; the
// Hann window keeps components of other orders and non-synchronous whirl (not on the bins)
// from leaking into the order bins (sidelobes fall as 1/d^3 instead of 1/d). Why resampling
// and a DFT rather than a Vold-Kalman filter: in the angle domain an order is a fixed
// frequency, so the estimate is exact for steady components and its only error in a run-up is
// the amplitude change over one window (window_revolutions sets the trade-off between speed
// resolution and order resolution 1 / window_revolutions); it needs no filter bandwidth to
// tune, and it gives the waterfall from the same windows. A Vold-Kalman filter would track
// closer to a fast resonance passage (no window length) at the cost of a global least-squares
// solve and a bandwidth choice; the window here is a few revolutions, short against any
// resonance passage at the rates a rotor is run up.
// Reported per window: the mean speed [rpm] and time [s] of its samples, and per channel and
// order the amplitude A [m] and phase theta [deg] (x ~ A cos(k phi + theta): theta < 0 is a lag
// behind the unbalance at angle 0 of the shaft reference). The waterfall (cascade) holds per
// window and channel the amplitude of every bin 0, 1/W, 2/W, ... up to waterfall_max_order;
// bin j is at the frequency (j / W) * speed / 60 [Hz].
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "core/model/model.h"

namespace rotordem::core {

struct RunupOptions {
  double from_rpm = 0.0, to_rpm = 0.0;  // > 0, different
  double rate_rpm_per_s = 0.0;          // sign (to - from); |rate| > 0
  std::vector<double> orders{1.0};      // > 0 each (0 = the mean is allowed)
  std::vector<std::string> elements;    // channels; empty = every element with lateral DOFs
  int steps_per_revolution = 400;       // RK4 steps per revolution at the highest speed
  int settle_revolutions = 200;         // at from_rpm before the ramp
  int samples_per_revolution = 64;      // angle-domain resampling
  int window_revolutions = 8;           // order resolution 1 / window_revolutions
  int hop_revolutions = 2;              // a window every hop revolutions
  double waterfall_max_order = 4.0;     // highest order kept in the waterfall
  double safety_factor = 0.5;           // of the RK4 stability estimate
};

struct OrderTrack {
  std::string channel;                  // "element.x" / "element.y"
  double order = 1.0;
  std::vector<double> amplitude;        // [m] per window
  std::vector<double> phase_deg;        // [deg] per window, in (-180, 180]
  // Largest amplitude over the run and its speed (parabola through the three windows around
  // the maximum window).
  double peak_amplitude = 0.0;          // [m]
  double peak_speed_rpm = 0.0;          // [rpm]
};

struct RunupResult {
  enum class Status { completed, diverged, cancelled };
  Status status = Status::completed;
  std::string reason;                   // diverged / cancelled: why and where
  double reached_rpm = 0.0;             // drive speed at the end of the run
  double dt = 0.0;                      // [s]
  std::string step_limited_by;          // "steps_per_revolution" or the stability estimate's
  double ramp_time = 0.0;               // [s]
  std::int64_t steps = 0;
  std::vector<std::string> channels;
  std::vector<double> window_speed_rpm; // [rpm] per window
  std::vector<double> window_time;      // [s] from the ramp start
  std::vector<OrderTrack> orders;       // channel-major: channels x orders
  // waterfall[w][c][j]: window w, channel c, bin j at order j / window_revolutions [m].
  std::vector<double> waterfall_orders;
  std::vector<std::vector<std::vector<double>>> waterfall;
  std::vector<std::string> warnings;
  double wall_time_s = 0.0;
};

const char* to_string(RunupResult::Status s);

// Throws std::invalid_argument naming the option for bad options (speeds, rate sign, an order
// that is not a bin of the window, an unknown or fixed element, a free-spin-only drive).
void check_runup_options(const Model& m, const RunupOptions& o);

struct RunupHooks {
  const std::atomic<bool>* cancel = nullptr;       // polled every revolution
  std::function<void(double fraction)> progress;  // 0..1, a few hundred times per run
};

RunupResult runup(const Model& m, const RunupOptions& o, const RunupHooks& hooks = {});

}  // namespace rotordem::core
