#include "api/sweep_output.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "api/detail/hdf5_util.h"
#include "api/result_hdf5.h"
#include "api/result_json.h"

namespace rotordem::api {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json finite_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

template <class T>
nlohmann::json optional_json(const std::optional<T>& v) {
  if (!v) return nullptr;
  if constexpr (std::is_floating_point_v<T>) return finite_or_null(*v);
  return *v;
}

const char* plane_name(core::PoincarePlane p) {
  switch (p) {
    case core::PoincarePlane::x_y:
      return "x_y";
    case core::PoincarePlane::x_vx:
      return "x_vx";
    case core::PoincarePlane::y_vy:
      return "y_vy";
  }
  return "x_y";
}

nlohmann::json evidence_json(const core::analysis::Evidence& e) {
  nlohmann::json components = nlohmann::json::array();
  for (const core::analysis::SpectralPeak& p : e.components) {
    components.push_back({{"label", p.label},
                          {"fraction_of_running_speed", finite_or_null(p.fraction)},
                          {"frequency_hz", finite_or_null(p.frequency)},
                          {"amplitude", finite_or_null(p.amplitude)},
                          {"nearest_fraction", std::to_string(p.nearest.p) + "/" + std::to_string(p.nearest.q)},
                          {"on_fraction", p.on_fraction}});
  }
  return {{"num_points", e.num_points},
          {"period_candidate", e.period_candidate},
          {"period_mismatch", finite_or_null(e.period_mismatch)},
          {"period_tolerance", finite_or_null(e.period_tolerance)},
          {"transient", e.transient},
          {"contraction_rate", finite_or_null(e.contraction_rate)},
          {"revolutions_to_converge", finite_or_null(e.revolutions_to_converge)},
          {"num_clusters", e.num_clusters},
          {"cluster_spread", finite_or_null(e.cluster_spread)},
          {"cluster_radius", finite_or_null(e.cluster_radius)},
          {"cluster_period", e.cluster_period},
          {"rotation_number", optional_json(e.rotation_number)},
          {"on_closed_curve", optional_json(e.on_closed_curve)},
          {"lyapunov_per_revolution", optional_json(e.lle)},
          {"lyapunov_spread", optional_json(e.lle_spread)},
          {"lyapunov_standard_error", optional_json(e.lle_standard_error)},
          {"zero_one_k", optional_json(e.k)},
          {"spectrum_components", components},
          {"broadband_floor_db", optional_json(e.broadband_floor_db)},
          {"notes", e.notes},
          {"units", {{"period_mismatch", "clearance (nondimensional state)"},
                     {"lyapunov_per_revolution", "1/rev"},
                     {"zero_one_k", "-"}}}};
}

nlohmann::json speed_json(const core::SpeedResult& s) {
  const core::analysis::Classification& c = s.classification;
  nlohmann::json poincare = nlohmann::json::object();
  for (const core::PoincareSeries& p : s.run.poincare) {
    poincare[p.element] = {{"x", p.x}, {"y", p.y}, {"vx", p.vx}, {"vy", p.vy},
                           {"units", {{"x", "m"}, {"y", "m"}, {"vx", "m/s"}, {"vy", "m/s"}}}};
  }
  return {{"rpm", s.speed_rpm},
          {"regime", c.regime.empty() ? nlohmann::json(nullptr) : nlohmann::json(c.regime)},
          {"period", c.period},
          {"confidence", finite_or_null(c.confidence)},
          {"classification_status", core::analysis::to_string(c.status)},
          {"classification_reason", c.reason},
          {"observed_element", s.observed_element},
          {"length_scale_m", finite_or_null(s.length_scale)},
          {"transient_revolutions", finite_or_null(s.transient_revolutions)},
          {"transient_converged", s.transient_converged},
          {"evidence", evidence_json(c.evidence)},
          {"run", run_summary_to_json(s.run)},
          {"poincare", poincare}};
}

// The sweep group's datasets go through the shared helpers (units attribute, large arrays
// chunked and compressed).
using detail::set_attribute;
using detail::write_array;
using detail::write_string_dataset;

void write_sweep_group(H5::Group& root, const core::JobDesc& job, const core::SweepResult& r) {
  H5::Group g = root.createGroup("sweep");
  set_attribute(g, "plane", std::string(plane_name(job.analysis.plane)));
  set_attribute(g, "start", std::string(job.sweep.start == core::SweepStart::cold ? "cold" : "continuation"));
  set_attribute(g, "direction", std::string(job.sweep.direction == core::SweepDirection::up ? "up" : "down"));
  set_attribute(g, "wall_time_s", r.wall_time_s);
  set_attribute(g, "threads", r.threads);
  std::vector<double> rpm, confidence, lle, lle_se, k, transient, scale;
  std::vector<int> period, converged, run_index;
  std::vector<std::string> regime, observed, analysis;
  std::vector<double> b_rpm, b_x, b_y, b_vx, b_vy;
  for (std::size_t i = 0; i < r.speeds.size(); ++i) {
    const core::SpeedResult& s = r.speeds[i];
    const core::analysis::Classification& c = s.classification;
    rpm.push_back(s.speed_rpm);
    regime.push_back(c.regime);
    period.push_back(c.period);
    confidence.push_back(c.confidence);
    lle.push_back(c.evidence.lle.value_or(kNaN));
    lle_se.push_back(c.evidence.lle_standard_error.value_or(kNaN));
    k.push_back(c.evidence.k.value_or(kNaN));
    transient.push_back(s.transient_revolutions);
    converged.push_back(s.transient_converged ? 1 : 0);
    scale.push_back(s.length_scale);
    observed.push_back(s.observed_element);
    analysis.push_back(speed_json(s).dump());
    for (const core::PoincareSeries& p : s.run.poincare) {
      if (p.element != s.observed_element) continue;
      for (std::size_t j = 0; j < p.x.size(); ++j) {
        run_index.push_back(static_cast<int>(i));
        b_rpm.push_back(s.speed_rpm);
        b_x.push_back(p.x[j]);
        b_y.push_back(p.y[j]);
        b_vx.push_back(p.vx[j]);
        b_vy.push_back(p.vy[j]);
      }
    }
  }
  write_array(g, "speed_rpm", rpm, "rpm");
  write_string_dataset(g, "regime", regime);
  write_array(g, "period", period, "-");
  write_array(g, "confidence", confidence, "-");
  write_array(g, "lyapunov_per_revolution", lle, "1/rev");
  write_array(g, "lyapunov_standard_error", lle_se, "1/rev");
  write_array(g, "zero_one_k", k, "-");
  write_array(g, "transient_revolutions", transient, "rev");
  write_array(g, "transient_converged", converged, "-");
  write_array(g, "length_scale", scale, "m");
  write_string_dataset(g, "observed_element", observed);
  write_string_dataset(g, "analysis_json", analysis);
  H5::Group b = g.createGroup("bifurcation");
  set_attribute(b, "description",
                std::string("Poincare points of each speed's observed element, one row per point"));
  write_array(b, "run_index", run_index, "-");
  write_array(b, "speed_rpm", b_rpm, "rpm");
  write_array(b, "x", b_x, "m");
  write_array(b, "y", b_y, "m");
  write_array(b, "vx", b_vx, "m/s");
  write_array(b, "vy", b_vy, "m/s");
  detail::annotate_sweep_group(g);
}

}  // namespace

nlohmann::json speed_summary_json(const core::SpeedResult& speed) { return speed_json(speed); }

nlohmann::json sweep_summary_json(const core::JobDesc& job, const core::SweepResult& result) {
  nlohmann::json speeds = nlohmann::json::array();
  for (const core::SpeedResult& s : result.speeds) speeds.push_back(speed_json(s));
  return {{"name", job.name},
          {"speeds", speeds},
          {"warnings", result.warnings},
          {"threads", result.threads},
          {"wall_time_s", result.wall_time_s},
          {"cancelled", result.cancelled},
          {"plane", plane_name(job.analysis.plane)}};
}

void write_sweep_hdf5(const std::string& path, const nlohmann::json& job_document,
                      const core::JobDesc& job, const core::SweepResult& result) {
  write_file_atomically(path, [&](H5::H5File& file) {
    H5::Group root = file.openGroup("/");
    write_scene(root, job.scene);
    {
      const H5::StrType st = detail::string_type();
      H5::DataSet ds = root.createDataSet("job", st, H5::DataSpace(H5S_SCALAR));
      ds.write(job_document.dump(2), st);
      set_attribute(ds, "content_type", std::string("application/json"));
      detail::annotate_root(root);
    }
    for (std::size_t k = 0; k < result.speeds.size(); ++k) {
      H5::Group run = create_run_group(root, k);
      write_run(run, result.speeds[k].run);
    }
    write_sweep_group(root, job, result);
  });
}

}  // namespace rotordem::api
