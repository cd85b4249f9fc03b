// Timeline: the once-per-revolution section times of a run and its recorded window, shared by
// every run loop (core/run/run_loop.h).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/model/drive.h"
#include "core/model/state.h"
#include "core/model/workspace.h"
#include "core/run/recorder.h"
#include "core/run/run.h"
#include "core/run/run_loop.h"
#include "core/run/simulate.h"

namespace rotordem::core::detail {

// The once-per-revolution time line and the recorded window, shared by the fixed-step and the
// adaptive loop. Sections k = 0, 1, ... are at drive phase section_phase + 2 pi k; the window
// starts after the discarded revolutions (or when the transient monitor says so) and keeps
// `keep` sections. A refinement restarts it at the next section.
class Timeline {
 public:
  Timeline(const RunConfig& cfg, const RunHooks& hooks, const DriveProfile& drive, double t0,
           bool revolving, double tolerance)
      : hooks_(hooks), drive_(drive) {
    phase0_ = cfg.section_phase - kTwoPi * std::floor(cfg.section_phase / kTwoPi);
    discard_ = revolving ? std::llround(std::max(0.0, cfg.discard_revolutions)) : 0;
    keep_ = revolving ? std::max<std::int64_t>(1, std::llround(cfg.revolutions)) : 0;
    while (revolving && time(next_k) < t0 - tolerance) ++next_k;
    first_k_ = next_k;  // sections are counted from the start state
    discard_k_ = first_k_ + discard_;
    record_k_ = hooks.transient_done ? -1 : discard_k_;  // -1: decided by the monitor
    max_discard_ = hooks.transient_done
                       ? std::max(hooks.max_discard_revolutions, static_cast<double>(discard_))
                       : static_cast<double>(discard_);
    recording = !revolving;
  }

  double time(std::int64_t k) const {
    return drive_.time_of_phase(phase0_ + kTwoPi * static_cast<double>(k));
  }
  // End of the recorded window (+inf until it has started).
  double end_time() const { return recording ? time(record_k_ + keep_) : kInf; }
  // Every recorded sample must come from the final step: restart at the next section.
  void restart() {
    if (!recording) return;
    recording = false;
    record_k_ = -2;
  }
  // The transient goes on to section k at least (the step changed before the window: its
  // attractor is reached again); a monitor is asked from there on.
  void defer_recording(std::int64_t k) {
    if (recording) return;
    discard_k_ = std::max(discard_k_, k);
    if (record_k_ >= 0) record_k_ = std::max(record_k_, k);
  }
  // The last discarded section (the first section when nothing is discarded).
  std::int64_t last_transient_section() const { return std::max(first_k_, discard_k_ - 1); }
  std::int64_t first_section() const { return first_k_; }
  double progress() const {
    const std::int64_t end_k = (record_k_ >= 0 ? record_k_ : discard_k_) + keep_;
    return std::min(1.0, static_cast<double>(next_k - first_k_) /
                             static_cast<double>(std::max<std::int64_t>(1, end_k - first_k_)));
  }
  std::int64_t keep() const { return keep_; }

  // Section k with state `at` (time ts): maybe start recording; record the point. Returns true
  // when the recording started here.
  bool on_section(const State& at, double ts, std::int64_t k, Recorder& rec, const Workspace& ws,
                  RunResult& r) {
    bool started = false;
    if (!recording) {
      bool start_now = false;
      if (record_k_ == -2) {
        start_now = true;
      } else if (hooks_.transient_done) {
        if (k >= discard_k_) {
          if (static_cast<double>(k - first_k_) >= max_discard_) {
            start_now = true;
            if (max_discard_ > static_cast<double>(discard_)) {
              r.warnings.push_back("transient not converged after " + fmt(max_discard_) +
                                   " revolutions: recording anyway");
            }
          } else {
            start_now = hooks_.transient_done(static_cast<int>(k), at);
          }
        }
      } else {
        start_now = k >= record_k_;
      }
      if (start_now) {
        recording = true;
        started = true;
        record_k_ = k;
        rec.clear();
        rec.begin(at, ws);
        r.record_start_time = ts;
      }
    }
    if (recording && k < record_k_ + keep_) rec.section(at.q, at.v, ts, ws);
    return started;
  }

  std::int64_t next_k = 0;  // next section to process
  bool recording = false;

 private:
  const RunHooks& hooks_;
  const DriveProfile& drive_;
  double phase0_ = 0.0;
  std::int64_t discard_ = 0, keep_ = 0, first_k_ = 0, discard_k_ = 0, record_k_ = 0;
  double max_discard_ = 0.0;
};

}  // namespace rotordem::core::detail
