#include "tests/bench/bench_scenes.h"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "api/scene_json.h"
#include "core/model/compile.h"

namespace rotordem::bench {

std::filesystem::path examples_dir() {
  if (const char* env = std::getenv("ROTORDEM_EXAMPLES")) return env;
  return std::filesystem::path(ROTORDEM_SOURCE_DIR) / "api" / "examples";
}

core::Scene load_scene_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream os;
  os << in.rdbuf();
  const nlohmann::json doc = nlohmann::json::parse(os.str());
  api::LoadResult<core::Scene> r = api::parse_scene(doc.contains("scene") ? doc["scene"] : doc);
  if (!r.ok()) throw std::runtime_error(path.string() + ": " + r.errors.front().pointer + " " +
                                        r.errors.front().message);
  return *r.value;
}

std::shared_ptr<const core::Model> compile_scene(const core::Scene& s) {
  core::CompileResult r = core::compile(s);
  if (!r.ok()) {
    throw std::runtime_error(s.name + ": " + r.errors.front().pointer + " " +
                             r.errors.front().message);
  }
  return r.model;
}

core::Scene adiletta_rigid() {
  core::Scene s = load_scene_file(examples_dir() / "adiletta_rig.json");
  for (core::BendingLinkDesc& l : s.bending_links) l.rigid = true;
  return s;
}

core::Scene jeffcott_rub(bool gravity) {
  core::Scene s = load_scene_file(examples_dir() / "jeffcott_rub.json");
  if (gravity) s.gravity = {0.0, -9.81};
  return s;
}

core::Scene multi_span(std::string* source) {
  const std::filesystem::path tg = examples_dir() / "turbine_generator.json";
  if (std::filesystem::exists(tg)) {
    *source = "api/examples/turbine_generator.json";
    return load_scene_file(tg);
  }
  *source = "built in tests/bench/bench_scenes.cc";
  using core::ElementDesc;
  core::Scene s;
  s.name = "two_span_rotor";
  auto disk = [](const std::string& name, double mass, double radius) {
    ElementDesc e;
    e.name = name;
    e.shape = core::ElementShape::disk;
    e.mass = mass;
    e.radius = radius;
    e.polar_inertia = 0.5 * mass * radius * radius;
    e.spin = core::SpinMode::driven;
    e.support.kind = core::SupportKind::free;
    return e;
  };
  auto ring = [](const std::string& name, double bore) {
    ElementDesc e;
    e.name = name;
    e.shape = core::ElementShape::ring;
    e.mass = 10.0;
    e.radius = bore;
    e.spin = core::SpinMode::none;
    e.support.kind = core::SupportKind::fixed;
    return e;
  };
  constexpr double kJournalR = 0.025, kClearance = 1e-4;
  const char* journals[3] = {"journal_a", "journal_b", "journal_c"};
  for (const char* j : journals) s.elements.push_back(disk(j, 2.0, kJournalR));
  s.elements.push_back(disk("disk_1", 20.0, 0.15));
  s.elements.push_back(disk("disk_2", 20.0, 0.15));
  for (const char* j : journals) {
    s.elements.push_back(ring(std::string("housing_") + (j + 8), kJournalR + kClearance));
  }
  core::ShaftDesc sh;
  sh.name = "shaft";
  sh.segments.push_back({0.8, 0.05, 0.0, 2.1e11, 8e10, 7850.0, 8});
  sh.stations = {{"journal_a", 0.0}, {"disk_1", 0.2}, {"journal_b", 0.4},
                 {"disk_2", 0.6},    {"journal_c", 0.8}};
  sh.stiffness_proportional_damping = 2e-5;
  s.shafts.push_back(sh);
  for (const char* j : journals) {
    core::BearingDesc b;
    b.journal = j;
    b.housing = std::string("housing_") + (j + 8);
    b.length = 0.03;
    b.diameter = 2 * kJournalR;
    b.clearance = kClearance;
    b.viscosity = 0.02;
    s.bearings.push_back(b);
  }
  s.unbalances.push_back({"disk_1", 1e-3, 0.02, 0.0});
  s.unbalances.push_back({"disk_2", 1e-3, 0.02, 1.5});
  s.gravity = {0.0, -9.81};
  s.drive.speed_rpm = 3000.0;
  return s;
}

std::vector<BenchScene> all_scenes() {
  std::vector<BenchScene> out;
  const core::Scene rig = adiletta_rigid();
  auto rig_scene = [&](const std::string& name, double rpm, int period, bool chaotic,
                       const std::string& what) {
    BenchScene b;
    b.name = name;
    b.description = what;
    b.scene = rig;
    b.model = compile_scene(rig);
    b.rpm = rpm;
    b.observed = "journal_left";
    b.length = 0.25e-3;
    b.discard = 400;
    b.keep = chaotic ? 2000 : 32;
    b.period = period;
    b.chaotic = chaotic;
    return b;
  };
  out.push_back(rig_scene("oil_p1", 3000.0, 1, false,
                          "Adiletta rig (rigid), oil film only, Period-1 at 3000 rpm"));
  out.push_back(rig_scene("oil_p2", 4600.0, 2, false,
                          "Adiletta rig (rigid), oil film only, Period-2 at 4600 rpm"));
  out.push_back(rig_scene("chaotic", 6450.0, 1, true,
                          "Adiletta rig (rigid), chaotic at 6450 rpm (Poincare cloud, sliced W1)"));
  auto rub_scene = [](const std::string& name, bool gravity, double rpm, const std::string& what) {
    BenchScene b;
    b.name = name;
    b.description = what;
    b.scene = jeffcott_rub(gravity);
    b.model = compile_scene(b.scene);
    b.rpm = rpm;
    b.observed = "rotor";
    b.length = 1e-4;
    b.discard = 300;
    b.keep = 32;
    b.rub = true;
    return b;
  };
  out.push_back(rub_scene("rub_intermittent", true, 0.86 * 9549.3,
                          "jeffcott_rub.json with gravity at 0.86 omega_n: one rub per revolution"));
  out.push_back(rub_scene("rub_persistent", false, 9549.3,
                          "jeffcott_rub.json at omega_n: full annular rub (permanent contact)"));
  {
    BenchScene b;
    std::string source;
    b.scene = multi_span(&source);
    b.name = "multi_span";
    b.description = "two-span shaft on three oil-film bearings (" + source + ") at 3000 rpm";
    b.model = compile_scene(b.scene);
    b.rpm = b.scene.drive.speed_rpm > 0.0 ? b.scene.drive.speed_rpm : 3000.0;
    b.observed = b.model->bearings.front().name.substr(0, b.model->bearings.front().name.find(':'));
    b.length = b.model->bearings.front().clearance;
    b.discard = 200;
    b.keep = 16;
    out.push_back(b);
  }
  return out;
}

}  // namespace rotordem::bench
