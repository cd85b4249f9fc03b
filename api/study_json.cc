#include "api/study_json.h"

namespace rotordem::api {

using nlohmann::json;

json runup_to_json(const core::RunupOptions& o, const core::RunupResult& r) {
  json peaks = json::array(), tracks = json::array();
  for (const core::OrderTrack& t : r.orders) {
    peaks.push_back({{"channel", t.channel},
                     {"order", t.order},
                     {"peak_amplitude_m", t.peak_amplitude},
                     {"peak_speed_rpm", t.peak_speed_rpm}});
    tracks.push_back({{"channel", t.channel},
                      {"order", t.order},
                      {"amplitude_m", t.amplitude},
                      {"phase_deg", t.phase_deg}});
  }
  json out = {
      {"status", core::to_string(r.status)},
      {"from_rpm", o.from_rpm},
      {"to_rpm", o.to_rpm},
      {"rate_rpm_per_s", o.rate_rpm_per_s},
      {"reached_rpm", r.reached_rpm},
      {"method",
       {{"integrator", "rk4"},
        {"dt_s", r.dt},
        {"step_limited_by", r.step_limited_by},
        {"steps", r.steps},
        {"ramp_time_s", r.ramp_time},
        {"settle_revolutions", o.settle_revolutions},
        {"order_tracking",
         "angle-domain resampling (cubic Hermite) and a Hann-windowed DFT per window"},
        {"samples_per_revolution", o.samples_per_revolution},
        {"window_revolutions", o.window_revolutions},
        {"hop_revolutions", o.hop_revolutions},
        {"phase_convention", "x ~ A cos(k phi + phase), phi the drive angle"}}},
      {"channels", r.channels},
      {"orders", peaks},
      {"windows", {{"speed_rpm", r.window_speed_rpm}, {"time_s", r.window_time}}},
      {"order_tracks", tracks},
      {"waterfall", {{"orders", r.waterfall_orders}, {"amplitude_m", r.waterfall}}},
      {"warnings", r.warnings},
      {"wall_time_s", r.wall_time_s}};
  if (!r.reason.empty()) out["reason"] = r.reason;
  return out;
}

}  // namespace rotordem::api
