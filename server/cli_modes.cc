// rotordem modes SCENE.json [--rpm N] [--max-modes N]: linearised natural frequencies and mode
// shapes (lateral bending and torsion) and the span reduction of every shaft
// (core/study/modes.h says exactly what is solved): a table on a terminal, JSON with --json or
// when stdout is not a terminal (a pipe, a file), so that scripts get the full report without
// a flag.
#include <unistd.h>

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/scene_json.h"
#include "core/study/modes.h"
#include "server/cli_args.h"
#include "server/cli_commands.h"

namespace rotordem::cli {

int modes_main(int argc, char** argv);
int campbell_main(ParsedArgs& args, const std::string& grid);  // server/cli_campbell.cc

namespace {

using nlohmann::json;

const std::vector<OptionSpec>& modes_options() {
  static const std::vector<OptionSpec> specs = {
      {"rpm", "N", "speed [rpm] > 0: lateral modes with the oil films linearised at the static "
                   "equilibrium at N rpm (damped, complex); absent: at rest, journals pinned; "
                   "FROM:TO:STEP: the Campbell diagram over that grid (critical speeds, "
                   "stability threshold)"},
      {"max-modes", "N", "modes listed per problem, lowest first (default 10)"},
      {"orders", "K,K", "with --rpm FROM:TO:STEP (Campbell diagram): running-speed orders whose "
                        "crossings are the critical speeds (default 1)"},
      {"no-shapes", "", "omit the mode shapes"},
      {"no-fe-check", "", "skip the FE check (consistent-mass beam elements) of the undamped "
                          "problems"},
      {"json", "", "print the JSON report even on a terminal (the default when stdout is not "
                   "a terminal)"},
      {"table", "", "print the table even when stdout is not a terminal"},
      {"compact", "", "one-line JSON instead of indented"},
  };
  return specs;
}

json matrix(const Eigen::MatrixXd& a) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < a.cols(); ++j) row.push_back(a(i, j));
    rows.push_back(row);
  }
  return rows;
}

json vector(const Eigen::VectorXd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

json complex_vector(const Eigen::VectorXcd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back({v[i].real(), v[i].imag()});
  return out;
}

json problem_json(const core::ModeProblem& p, bool shapes, json* summary_hz, json* summary_fe) {
  json modes = json::array();
  int index = 0;
  for (const core::Mode& m : p.modes) {
    json j = {{"mode", ++index}, {"frequency_hz", m.frequency_hz}};
    summary_hz->push_back(m.frequency_hz);
    if (p.damped) {
      j["damping_ratio"] = m.damping_ratio;
      j["stable"] = m.stable;
      j["whirl"] = m.direction;
      if (shapes) {
        j["shape_x"] = complex_vector(m.shape_x);
        j["shape_y"] = complex_vector(m.shape_y);
      }
    } else {
      j["rigid_body"] = m.rigid_body;
      if (m.direction != "torsion") j["direction"] = m.direction;
      if (m.fe_check_hz) {
        j["fe_check_hz"] = *m.fe_check_hz;
        summary_fe->push_back(*m.fe_check_hz);
        if (*m.fe_check_hz > 0.0) {
          j["fe_relative_difference"] = (m.frequency_hz - *m.fe_check_hz) / *m.fe_check_hz;
        }
      }
      if (shapes) j["shape"] = vector(m.shape);
    }
    modes.push_back(j);
  }
  json out = {{"description", p.description},   {"damped", p.damped},
              {"num_dof", p.num_dof},           {"num_rigid_body", p.num_rigid_body},
              {"fe_check", p.fe_check},         {"modes", modes}};
  if (p.damped) out["num_overdamped"] = p.num_overdamped;
  return out;
}

json report_json(const core::Scene& scene, const core::Model& model, const core::ModesReport& r,
                 bool shapes) {
  json nodes = json::array();
  for (const core::ModeNode& n : r.nodes) {
    json j = {{"element", n.name}, {"mass_kg", n.mass}, {"polar_inertia_kg_m2", n.polar_inertia}};
    if (!n.shaft.empty()) {
      j["shaft"] = n.shaft;
      j["position_m"] = n.position;
    }
    nodes.push_back(j);
  }
  json summary = {{"lateral_hz", json::array()}, {"lateral_fe_check_hz", json::array()},
                  {"torsional_hz", json::array()}, {"torsional_fe_check_hz", json::array()}};
  json lateral = problem_json(r.lateral, shapes, &summary["lateral_hz"], &summary["lateral_fe_check_hz"]);
  json torsional =
      problem_json(r.torsional, shapes, &summary["torsional_hz"], &summary["torsional_fe_check_hz"]);
  json bearings = json::array();
  for (const core::BearingLinearisation& b : r.bearings) {
    bearings.push_back({{"bearing", b.name},
                        {"eccentricity", b.eccentricity},
                        {"attitude_deg", b.attitude_deg},
                        {"journal_offset_m", {b.offset[0], b.offset[1]}},
                        {"film_force_n", {b.force[0], b.force[1]}},
                        {"stiffness_n_per_m", matrix(b.stiffness)},
                        {"damping_n_s_per_m", matrix(b.damping)}});
  }
  json spans = json::array();
  for (const core::ShaftSpans& s : r.spans) {
    json supports = json::array(), loads = json::array();
    for (std::size_t i = 0; i < s.support_elements.size(); ++i) {
      supports.push_back({{"element", model.element_names[s.support_elements[i]]},
                          {"position_m", s.support_positions[i]}});
    }
    for (std::size_t i = 0; i < s.load_elements.size(); ++i) {
      loads.push_back({{"element", model.element_names[s.load_elements[i]]},
                       {"position_m", s.load_positions[i]},
                       {"span", s.load_span[i]}});
    }
    json j = {{"shaft", s.shaft}, {"note", s.note}, {"supports", supports}, {"loads", loads}};
    if (s.reduction) {
      const core::SpanReduction& red = *s.reduction;
      j["conventions"] =
          "per unit load along +w at each load point (columns); moments M = EI w'' (hogging "
          "over an interior support positive); reactions: force of the support on the shaft; "
          "span 0 / num_supports: left / right overhang";
      j["support_moments_n_m_per_n"] = matrix(red.support_moments);
      j["reactions_n_per_n"] = matrix(red.reactions);
      j["flexibility_m_per_n"] = matrix(red.flexibility);
      j["equivalent_stiffness_n_per_m"] = vector(red.equivalent_stiffness);
      j["equivalent_load_coefficients"] = matrix(red.equivalent_load_coefficients);
    }
    spans.push_back(j);
  }
  json out = {{"scene", scene.name},
              {"speed_rpm", r.speed_rpm},
              {"summary", summary},
              {"assumptions", r.assumptions},
              {"warnings", r.warnings},
              {"nodes", nodes},
              {"lateral", lateral},
              {"torsional", torsional},
              {"span_reduction", spans}};
  if (r.speed_rpm > 0.0) {
    out["bearings"] = bearings;
    json eq = json::array();
    for (const core::Vec2& p : r.equilibrium) eq.push_back({p[0], p[1]});
    out["static_equilibrium_m"] = eq;  // [x, y] per node, in the order of "nodes"
  }
  return out;
}

// ---- the table for a terminal ----

std::string fixed(double v, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << v;
  return out.str();
}

std::string general(double v) {
  std::ostringstream out;
  out << std::setprecision(4) << v;
  return out.str();
}

// Columns padded to their widest cell; the first row is the header, underlined.
void print_rows(std::ostream& out, const std::vector<std::vector<std::string>>& rows) {
  if (rows.empty()) return;
  std::vector<std::size_t> width(rows[0].size(), 0);
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < row.size() && i < width.size(); ++i) {
      width[i] = std::max(width[i], row[i].size());
    }
  }
  const auto line = [&](const std::vector<std::string>& row) {
    std::string text = " ";
    for (std::size_t i = 0; i < row.size(); ++i) {
      const std::size_t pad = width[i] - row[i].size();
      text += "  " + (i == 0 ? row[i] + std::string(pad, ' ') : std::string(pad, ' ') + row[i]);
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out << text << "\n";
  };
  line(rows[0]);
  std::vector<std::string> rule;
  for (std::size_t w : width) rule.push_back(std::string(w, '-'));
  line(rule);
  for (std::size_t r = 1; r < rows.size(); ++r) line(rows[r]);
}

void print_problem(std::ostream& out, const char* title, const core::ModeProblem& p) {
  out << "\n" << title << ": " << p.description << " (" << p.num_dof << " DOF";
  if (p.num_rigid_body > 0) out << ", " << p.num_rigid_body << " rigid-body";
  out << ")\n";
  if (p.modes.empty()) {
    out << "   no modes\n";
    return;
  }
  std::vector<std::vector<std::string>> rows;
  if (p.damped) {
    rows.push_back({"mode", "frequency [Hz]", "damping ratio", "whirl", "stable"});
  } else {
    rows.push_back({"mode", "frequency [Hz]", "FE check [Hz]", "difference", "direction"});
  }
  int index = 0;
  for (const core::Mode& m : p.modes) {
    std::vector<std::string> row = {std::to_string(++index), fixed(m.frequency_hz, 3)};
    if (p.damped) {
      row.push_back(fixed(m.damping_ratio, 4));
      row.push_back(m.direction);
      row.push_back(m.stable ? "yes" : "NO");
    } else {
      row.push_back(m.fe_check_hz ? fixed(*m.fe_check_hz, 3) : "-");
      row.push_back(m.fe_check_hz && *m.fe_check_hz > 0.0
                        ? fixed(100.0 * (m.frequency_hz - *m.fe_check_hz) / *m.fe_check_hz, 3) +
                              " %"
                        : "-");
      row.push_back(m.rigid_body ? "rigid body" : m.direction);
    }
    rows.push_back(row);
  }
  print_rows(out, rows);
  if (!p.damped && !p.fe_check.empty()) out << "   FE check: " << p.fe_check << "\n";
}

void print_table(std::ostream& out, const core::Scene& scene, const core::Model& model,
                 const core::ModesReport& r) {
  out << "rotordem modes: " << scene.name << ", "
      << (r.speed_rpm > 0.0 ? "linearised at " + general(r.speed_rpm) + " rpm"
                            : std::string("at rest (oil-film journals pinned)"))
      << ", " << r.nodes.size() << " nodes\n";
  print_problem(out, "Lateral", r.lateral);
  print_problem(out, "Torsional", r.torsional);
  if (!r.bearings.empty()) {
    out << "\nOil films at the static equilibrium\n";
    std::vector<std::vector<std::string>> rows = {
        {"bearing", "e/C", "attitude [deg]", "Kxx [N/m]", "Kxy", "Kyx", "Kyy", "Cxx [N s/m]",
         "Cyy"}};
    for (const core::BearingLinearisation& b : r.bearings) {
      rows.push_back({b.name, fixed(b.eccentricity, 4), fixed(b.attitude_deg, 2),
                      general(b.stiffness(0, 0)), general(b.stiffness(0, 1)),
                      general(b.stiffness(1, 0)), general(b.stiffness(1, 1)),
                      general(b.damping(0, 0)), general(b.damping(1, 1))});
    }
    print_rows(out, rows);
  }
  for (const core::ShaftSpans& s : r.spans) {
    out << "\nShaft " << s.shaft << ": " << s.support_elements.size() << " supports, "
        << s.load_elements.size() << " load points";
    if (!s.note.empty()) out << " (" << s.note << ")";
    out << "\n";
    if (!s.reduction) continue;
    std::vector<std::vector<std::string>> rows = {
        {"load point", "position [m]", "span", "equivalent stiffness [N/m]"}};
    for (std::size_t i = 0; i < s.load_elements.size(); ++i) {
      const Eigen::VectorXd& k = s.reduction->equivalent_stiffness;
      rows.push_back({model.element_names[s.load_elements[i]], fixed(s.load_positions[i], 3),
                      std::to_string(s.load_span[i]),
                      static_cast<Eigen::Index>(i) < k.size() ? general(k[static_cast<Eigen::Index>(i)])
                                                              : "-"});
    }
    print_rows(out, rows);
  }
  for (const std::string& w : r.warnings) out << "\nwarning: " << w << "\n";
  out << "\n(mode shapes, span matrices and assumptions: rotordem modes --json)\n";
}

}  // namespace

int modes_main(int argc, char** argv) {
  const std::string synopsis = "rotordem modes SCENE.json [--rpm N] [--max-modes N] [options]";
  ParsedArgs args = parse_args(argc, argv, 2, modes_options());
  if (args.help) {
    std::cout << usage(
        synopsis,
        "Prints the natural frequencies [Hz] and mode shapes at the DEM nodes of the "
        "scene linearised at rest: lateral bending with the supports as given (fixed, linear "
        "springs, bending links; an oil-film bearing has no stiffness at rest, so its journal "
        "is pinned to its housing) and torsion (driven elements clamped). With --rpm the "
        "lateral problem uses the oil-film coefficients linearised at the static equilibrium "
        "at that speed (damped complex modes, stability, whirl direction). Each undamped "
        "frequency is compared with an FE check (consistent-mass Hermite beam and rod "
        "elements). For every shaft the paper's span reduction is reported: support moments "
        "and reactions per unit load, equivalent stiffness 1/F_ii and equivalent-load "
        "coefficients F_ij/F_ii; these are reported quantities (the simulation applies the "
        "exact condensation of the beam onto its nodes at every step). Output: a table when "
        "stdout is a terminal, the full JSON report (with the mode shapes and span matrices) "
        "when it is not (a pipe or a file) or with --json; --table forces the table.",
        modes_options());
    return kExitOk;
  }
  if (const auto grid = args.get("rpm"); grid && grid->find(':') != std::string::npos) {
    return campbell_main(args, *grid);
  }
  if (args.positional.size() != 1) args.errors.push_back("expected exactly one SCENE.json");
  const std::optional<double> rpm = args.number("rpm");
  if (rpm && !(*rpm > 0.0)) args.errors.push_back("--rpm: expected a speed > 0 (omit it for the modes at rest)");
  const std::optional<int> max_modes = args.integer("max-modes", 1);
  if (args.has("json") && args.has("table")) args.errors.push_back("--json and --table exclude each other");
  if (report_usage_errors(args.errors, "modes")) return kExitUsage;
  const std::string& path = args.positional[0];
  const std::optional<api::LoadResult<core::Scene>> loaded = load_scene_file(path);
  if (!loaded) return kExitInvalidInput;
  const api::LoadResult<core::Scene>& scene = *loaded;
  core::ModesOptions options;
  options.speed_rpm = rpm.value_or(0.0);
  options.max_modes = max_modes.value_or(options.max_modes);
  options.fe_check = !args.has("no-fe-check");
  core::ModesReport report;
  try {
    report = core::analyse_modes(*scene.value, *scene.model, options);
  } catch (const std::exception& e) {
    std::cerr << "rotordem modes: " << path << ": " << e.what() << "\n";
    return kExitInvalidInput;
  }
  const bool table = args.has("table") || (!args.has("json") && ::isatty(STDOUT_FILENO) == 1);
  if (table) {
    print_table(std::cout, *scene.value, *scene.model, report);
    std::cout << std::flush;
    return kExitOk;
  }
  const json out = report_json(*scene.value, *scene.model, report, !args.has("no-shapes"));
  std::cout << (args.has("compact") ? out.dump() : out.dump(2)) << std::endl;
  return kExitOk;
}

}  // namespace rotordem::cli
