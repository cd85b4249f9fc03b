#include "api/job_json.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_set>

#include "api/detail/compile_scene.h"
#include "api/detail/job_fields.h"
#include "api/json_text.h"
#include "core/model/shaft_modal_reduction.h"

namespace rotordem::api {

namespace {

using detail::child_pointer;
using detail::format_number;

using ElementNames = std::unordered_set<std::string_view>;

ElementNames element_names(const core::Scene& scene) {
  ElementNames names;
  for (const core::ElementDesc& e : scene.elements) names.insert(e.name);
  return names;
}

void check_element_name(const std::string& name, const ElementNames& known, std::string pointer,
                        std::vector<Issue>& errors) {
  if (!known.contains(name)) {
    errors.push_back({std::move(pointer),
                      "unknown element \"" + name + "\": no element of the scene has this name"});
  }
}

void check_outputs(const core::OutputRequest& outputs, const ElementNames& known,
                   const std::string& pointer, std::vector<Issue>& errors) {
  for (std::size_t i = 0; i < outputs.orbit_elements.size(); ++i) {
    check_element_name(outputs.orbit_elements[i], known,
                       child_pointer(pointer + "/orbit_elements", i), errors);
  }
  for (std::size_t i = 0; i < outputs.poincare_elements.size(); ++i) {
    check_element_name(outputs.poincare_elements[i], known,
                       child_pointer(pointer + "/poincare_elements", i), errors);
  }
}

// The speeds of a range, or an error (to < from, too many speeds).
std::vector<double> range_speeds(const detail::SpeedRangeInput& range, const JobLimits& limits,
                                 std::vector<Issue>& errors) {
  const std::string pointer = "/sweep/range_rpm";
  if (range.to < range.from) {
    errors.push_back({pointer + "/to", "must be >= from (" + format_number(range.from) + "), got " +
                                           format_number(range.to)});
    return {};
  }
  const double count = speed_range_count(range.from, range.to, range.step);
  if (count > limits.max_speeds) {
    errors.push_back({pointer, "expands to " + format_number(count) +
                                   " speeds, more than the maximum of " +
                                   std::to_string(limits.max_speeds) +
                                   " per job: use a larger step or split the job"});
    return {};
  }
  return expand_speed_range(range.from, range.to, range.step);
}

// The speeds of an explicit list, sorted ascending, or an error (too many, duplicates).
std::vector<double> list_speeds(std::vector<double> speeds, const JobLimits& limits,
                                std::vector<Issue>& errors) {
  const std::string pointer = "/sweep/speeds_rpm";
  if (speeds.size() > static_cast<std::size_t>(limits.max_speeds)) {
    errors.push_back({pointer, "has " + std::to_string(speeds.size()) +
                                   " speeds, more than the maximum of " +
                                   std::to_string(limits.max_speeds) + " per job"});
    return {};
  }
  bool ok = true;
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (speeds[k] == speeds[i]) {
        errors.push_back({child_pointer(pointer, i), "duplicate speed " + format_number(speeds[i]) +
                                                         " rpm (also at " +
                                                         child_pointer(pointer, k) + ")"});
        ok = false;
        break;
      }
    }
  }
  if (!ok) return {};
  std::sort(speeds.begin(), speeds.end());
  return speeds;
}

core::SweepDesc make_sweep(const detail::SweepInput& input, const JobLimits& limits,
                           std::vector<Issue>& errors) {
  core::SweepDesc sweep;
  sweep.start = input.start;
  sweep.direction = input.direction;
  if (input.range_rpm) {
    sweep.speeds_rpm = range_speeds(*input.range_rpm, limits, errors);
  } else if (input.speeds_rpm) {
    sweep.speeds_rpm = list_speeds(*input.speeds_rpm, limits, errors);
  }
  if (sweep.direction == core::SweepDirection::down) {
    std::reverse(sweep.speeds_rpm.begin(), sweep.speeds_rpm.end());
  }
  return sweep;
}

}  // namespace

double speed_range_count(double from, double to, double step) {
  return std::ceil((to - from) / step - 0.5) + 1.0;
}

std::vector<double> expand_speed_range(double from, double to, double step) {
  // A last speed this close to `to` is `to` (0.1 + 2 * 0.1 is not 0.3).
  constexpr double kSnapToEndFraction = 1e-9;  // of a step
  const auto count = static_cast<std::size_t>(speed_range_count(from, to, step));
  std::vector<double> speeds(count);
  for (std::size_t i = 0; i < count; ++i) speeds[i] = from + static_cast<double>(i) * step;
  if (std::fabs(speeds.back() - to) <= kSnapToEndFraction * step) speeds.back() = to;
  return speeds;
}

namespace {

// numerics.shaft_reduction_hz > 0: the compiled model is replaced by its reduction (every path
// that runs a job loads it here: CLI sweep, the server's workers, broker workers).
void reduce_shafts_if_asked(const detail::JobNumericsInput& in, const core::RunConfig& numerics,
                            LoadResult<core::JobDesc>& result) {
  if (!(in.shaft_reduction_hz > 0.0) || !result.model) return;
  const std::string pointer = "/numerics/shaft_reduction_hz";
  if (numerics.integrator == core::IntegratorKind::bdf) {
    result.errors.push_back({pointer, "not with integrator bdf: its Jacobian assumes a diagonal "
                                      "mass matrix (use automatic, dopri5, rk4 or leapfrog)"});
    return;
  }
  try {
    result.model = std::make_shared<const core::Model>(
        core::reduce_shafts(*result.model, {in.shaft_reduction_hz}));
  } catch (const std::invalid_argument& e) {
    result.errors.push_back({pointer, e.what()});
  }
}

}  // namespace

LoadResult<core::JobDesc> load_job(const nlohmann::json& doc, const JobLimits& limits) {
  LoadResult<core::JobDesc> result;
  detail::JobInput input;
  detail::read_document(doc, "", input, result.errors);

  core::JobDesc job;
  job.name = input.name;
  job.run = input.run;
  job.numerics = input.numerics.config;
  job.analysis = input.analysis;
  // Range checks of the sweep were done by the reader; its relations only on valid fields.
  if (!detail::has_errors_under(result.errors, "/sweep")) {
    job.sweep = make_sweep(input.sweep, limits, result.errors);
  }
  const bool scene_ok = !detail::has_errors_under(result.errors, "/scene");
  if (scene_ok) {
    const ElementNames known = element_names(input.scene);
    check_outputs(job.numerics.outputs, known, "/numerics/outputs", result.errors);
    if (!job.analysis.element.empty()) {
      check_element_name(job.analysis.element, known, "/analysis/element", result.errors);
    }
    detail::compile_scene(input.scene, "/scene", result.model, result.errors, result.warnings);
    reduce_shafts_if_asked(input.numerics, job.numerics, result);
  }
  job.scene = std::move(input.scene);
  if (result.ok()) {
    result.value = std::move(job);
  } else {
    result.model.reset();
  }
  return result;
}

LoadResult<core::JobDesc> load_job_text(std::string_view text, const JobLimits& limits) {
  LoadResult<core::JobDesc> result;
  const auto doc = parse_json_text(text, result.errors);
  return doc ? load_job(*doc, limits) : result;
}

LoadResult<core::RunConfig> parse_run_config(const nlohmann::json& doc, const core::Scene* scene) {
  LoadResult<core::RunConfig> result;
  core::RunConfig config;
  detail::read_document(doc, "", config, result.errors);
  if (scene != nullptr)
    check_outputs(config.outputs, element_names(*scene), "/outputs", result.errors);
  if (result.ok()) result.value = std::move(config);
  return result;
}

}  // namespace rotordem::api
