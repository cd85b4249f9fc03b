// The HDF5 writer: the layout of api/HDF5_LAYOUT.md read back with the HDF5 C++ API, and the
// atomic write (temporary name, fsync, rename) on success and on failure.
#include "api/result_hdf5.h"

#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "api/scene_json.h"
#include "api/version.h"
#include "tests/api/synthetic_result.h"
#include "tests/api/test_util.h"

namespace rotordem::api {
namespace {

using nlohmann::json;
using testing::kPoincareSamples;
using testing::kSeriesSamples;
using testing::synthetic_result;
using testing::synthetic_scene;
using testing::TempDir;

// The UDUNITS-2 units every numeric dataset name must carry (independent of the writer's own
// tables); text datasets have none.
const std::map<std::string, std::string> kUnits = {{"t", "s"},
                                                   {"x", "m"},
                                                   {"y", "m"},
                                                   {"vx", "m/s"},
                                                   {"vy", "m/s"},
                                                   {"spin_angle", "rad"},
                                                   {"spin_rate", "rad/s"},
                                                   {"normal_force", "N"},
                                                   {"tangential_force", "N"},
                                                   {"penetration", "m"},
                                                   {"phase", "1"},
                                                   {"force_x", "N"},
                                                   {"force_y", "N"},
                                                   {"eccentricity", "1"},
                                                   {"max_radius", "m"},
                                                   {"min_x", "m"},
                                                   {"max_x", "m"},
                                                   {"min_y", "m"},
                                                   {"max_y", "m"},
                                                   {"contact_tangential_force", "N"},
                                                   {"contact_in_contact", "1"},
                                                   {"dof", "1"},
                                                   {"contact_pair", "1"}};

std::string string_attribute(H5::H5Object& object, const std::string& name) {
  H5::Attribute attribute = object.openAttribute(name);
  std::string value;
  attribute.read(attribute.getStrType(), value);
  return value;
}

template <class T>
T scalar_attribute(H5::H5Object& object, const std::string& name, const H5::PredType& type) {
  T value{};
  object.openAttribute(name).read(type, &value);
  return value;
}

double double_attribute(H5::H5Object& object, const std::string& name) {
  return scalar_attribute<double>(object, name, H5::PredType::NATIVE_DOUBLE);
}

hsize_t length(const H5::DataSet& dataset) {
  const H5::DataSpace space = dataset.getSpace();
  EXPECT_EQ(space.getSimpleExtentNdims(), 1);
  hsize_t dims[1] = {0};
  space.getSimpleExtentDims(dims);
  return dims[0];
}

template <class T>
std::vector<T> read_array(const H5::DataSet& dataset, const H5::PredType& type) {
  std::vector<T> values(length(dataset));
  if (!values.empty()) dataset.read(values.data(), type);
  return values;
}

std::vector<std::string> read_strings(const H5::DataSet& dataset) {
  std::vector<char*> pointers(length(dataset));
  const H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  if (!pointers.empty()) dataset.read(pointers.data(), type);
  std::vector<std::string> out(pointers.begin(), pointers.end());
  H5::DataSet::vlenReclaim(pointers.data(), type, dataset.getSpace());
  return out;
}

// Visits every dataset below `group` with its path.
void for_each_dataset(H5::Group& group, const std::string& path,
                      const std::function<void(H5::DataSet&, const std::string&)>& f) {
  for (hsize_t i = 0; i < group.getNumObjs(); ++i) {
    const std::string name = group.getObjnameByIdx(i);
    const std::string child = path + "/" + name;
    if (group.childObjType(name) == H5O_TYPE_GROUP) {
      H5::Group sub = group.openGroup(name);
      for_each_dataset(sub, child, f);
    } else {
      H5::DataSet dataset = group.openDataSet(name);
      f(dataset, child);
    }
  }
}

class ResultHdf5 : public ::testing::Test {
 protected:
  void SetUp() override { H5::Exception::dontPrint(); }  // failures are expected below
  TempDir dir_;
  std::filesystem::path file_ = dir_.path() / "run.h5";
};

TEST_F(ResultHdf5, FileHasItsAttributesAndTheScene) {
  write_run_file(file_, synthetic_scene(), synthetic_result());
  H5::H5File file(file_.string(), H5F_ACC_RDONLY);
  EXPECT_EQ(string_attribute(file, "format"), kResultFormat);
  EXPECT_EQ(scalar_attribute<int>(file, "format_version", H5::PredType::NATIVE_INT),
            kResultFormatVersion);
  EXPECT_EQ(string_attribute(file, "rotordem_version"), rotordem_version());
  EXPECT_TRUE(std::regex_match(string_attribute(file, "created"),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ)")));

  H5::DataSet scene = file.openDataSet("scene");
  EXPECT_EQ(string_attribute(scene, "content_type"), "application/json");
  std::string text;
  scene.read(text, scene.getStrType());
  const auto parsed = parse_scene(json::parse(text));
  ASSERT_TRUE(parsed.ok()) << testing::format_issues(parsed.errors);
  EXPECT_EQ(scene_to_json(*parsed.value), scene_to_json(synthetic_scene()));
}

TEST_F(ResultHdf5, RunGroupHasTheDocumentedLayout) {
  const core::RunResult result = synthetic_result();
  write_run_file(file_, synthetic_scene(), result);
  H5::H5File file(file_.string(), H5F_ACC_RDONLY);
  H5::Group run = file.openGroup("runs/0");

  EXPECT_EQ(double_attribute(run, "speed_rpm"), testing::kSpeedRpm);
  EXPECT_EQ(double_attribute(run, "dt"), testing::kDt);
  EXPECT_EQ(string_attribute(run, "status"), "completed");
  EXPECT_EQ(string_attribute(run, "integrator"), "leapfrog");
  EXPECT_EQ(scalar_attribute<std::int64_t>(run, "steps", H5::PredType::NATIVE_INT64), result.steps);
  EXPECT_FALSE(run.attrExists("divergence_reason"));
  const json units = json::parse(string_attribute(run, "attribute_units"));
  EXPECT_EQ(units.at("dt"), "s");
  EXPECT_EQ(units.at("speed_rpm"), "rpm");

  H5::Group orbit = run.openGroup("orbit/rotor");
  for (const char* name : {"t", "x", "y", "vx", "vy"}) {
    EXPECT_EQ(length(orbit.openDataSet(name)), kSeriesSamples) << name;
  }
  EXPECT_EQ(read_array<double>(orbit.openDataSet("x"), H5::PredType::NATIVE_DOUBLE),
            result.orbits[0].x);
  EXPECT_EQ(length(run.openDataSet("poincare/rotor/vy")), kPoincareSamples);

  H5::Group contact = run.openGroup("contacts/rotor:case");
  for (const char* name : {"t", "normal_force", "tangential_force", "penetration", "phase"}) {
    EXPECT_EQ(length(contact.openDataSet(name)), kSeriesSamples) << name;
  }
  H5::DataSet phase = contact.openDataSet("phase");
  EXPECT_EQ(read_array<std::int8_t>(phase, H5::PredType::NATIVE_INT8), result.contacts[0].phase);
  EXPECT_EQ(scalar_attribute<std::int64_t>(contact, "impacts", H5::PredType::NATIVE_INT64), 12);
  EXPECT_EQ(double_attribute(contact, "peak_normal_force"), 600.0);
  EXPECT_EQ(json::parse(string_attribute(contact, "attribute_units")).at("peak_penetration"), "m");
  // Rub statistics without a series (a bearing's metal contact): a group with attributes only.
  H5::Group bearing_contact = run.openGroup("contacts/journal_left:housing_left");
  EXPECT_EQ(bearing_contact.getNumObjs(), 0u);
  EXPECT_EQ(double_attribute(bearing_contact, "contact_time_fraction"), 0.0);

  for (const char* name : {"t", "force_x", "force_y", "eccentricity"}) {
    EXPECT_EQ(length(run.openDataSet(std::string("bearings/journal_left:housing_left/") + name)),
              kSeriesSamples)
        << name;
  }
  EXPECT_EQ(read_strings(run.openDataSet("extremes/element")),
            (std::vector<std::string>{"rotor", "journal_left"}));
  EXPECT_EQ(read_array<double>(run.openDataSet("extremes/max_y"), H5::PredType::NATIVE_DOUBLE),
            (std::vector<double>{1.0e-4, 1.0e-5}));
  EXPECT_EQ(read_strings(run.openDataSet("warnings")), result.warnings);

  H5::Group state = run.openGroup("final_state");
  EXPECT_EQ(double_attribute(state, "t"), result.final_state.t);
  EXPECT_EQ(length(state.openDataSet("q")), 4u);
  EXPECT_EQ(
      read_array<std::int8_t>(state.openDataSet("contact_in_contact"), H5::PredType::NATIVE_INT8),
      (std::vector<std::int8_t>{1, 0}));
}

TEST_F(ResultHdf5, EveryDatasetHasItsUnitsAndLongName) {
  write_run_file(file_, synthetic_scene(), synthetic_result());
  H5::H5File file(file_.string(), H5F_ACC_RDONLY);
  const std::set<std::string> text = {"scene", "warnings", "element"};
  const std::set<std::string> mixed = {"q", "v", "v_half"};  // m and rad: a comment, no units
  int count = 0;
  for_each_dataset(file, "", [&](H5::DataSet& dataset, const std::string& path) {
    ++count;
    EXPECT_TRUE(dataset.attrExists("long_name")) << path;
    const std::string name = path.substr(path.rfind('/') + 1);
    if (text.contains(name)) {
      EXPECT_FALSE(dataset.attrExists("units")) << path;
    } else if (mixed.contains(name)) {
      EXPECT_FALSE(dataset.attrExists("units")) << path;
      EXPECT_TRUE(std::regex_search(string_attribute(dataset, "comment"),
                                    std::regex("^mixed units")))
          << path;
    } else {
      ASSERT_TRUE(dataset.attrExists("units")) << path;
      ASSERT_TRUE(kUnits.contains(name)) << path;
      EXPECT_EQ(string_attribute(dataset, "units"), kUnits.at(name)) << path;
    }
  });
  // scene, warnings, orbit (7), poincare, contacts, bearings, extremes, final_state (5 + the
  // dof and contact_pair scales)
  constexpr int kDatasets = 1 + 1 + 7 + 5 + 5 + 4 + 6 + 5 + 2;
  EXPECT_EQ(count, kDatasets);
}

TEST_F(ResultHdf5, DivergedRunRecordsWhereAndWhy) {
  write_run_file(file_, synthetic_scene(), synthetic_result(core::RunStatus::diverged));
  H5::H5File file(file_.string(), H5F_ACC_RDONLY);
  H5::Group run = file.openGroup("runs/0");
  EXPECT_EQ(string_attribute(run, "status"), "diverged");
  EXPECT_EQ(string_attribute(run, "divergence_reason"), "penetration beyond bound");
  EXPECT_EQ(string_attribute(run, "divergence_element"), "rotor");
  EXPECT_EQ(double_attribute(run, "divergence_suggested_dt"), 1.0e-6);
  EXPECT_EQ(json::parse(string_attribute(run, "attribute_units")).at("divergence_time"), "s");
}

TEST_F(ResultHdf5, RunsOfASweepShareOneFile) {
  write_file_atomically(file_, [](H5::H5File& file) {
    write_scene(file, synthetic_scene());
    for (std::size_t k = 0; k < 3; ++k) {
      core::RunResult result = synthetic_result();
      result.speed_rpm = 1000.0 * static_cast<double>(k + 1);
      H5::Group run = create_run_group(file, k);
      write_run(run, result);
    }
  });
  H5::H5File file(file_.string(), H5F_ACC_RDONLY);
  H5::Group runs = file.openGroup("runs");
  EXPECT_EQ(runs.getNumObjs(), 3u);
  H5::Group third = runs.openGroup("2");
  EXPECT_EQ(double_attribute(third, "speed_rpm"), 3000.0);
}

TEST_F(ResultHdf5, EmptyResultKeepsTheLayout) {
  write_run_file(file_, synthetic_scene(), core::RunResult{});
  H5::H5File file(file_.string(), H5F_ACC_RDONLY);
  H5::Group run = file.openGroup("runs/0");
  for (const char* name : {"orbit", "poincare", "contacts", "bearings"}) {
    EXPECT_EQ(run.openGroup(name).getNumObjs(), 0u) << name;
  }
  EXPECT_EQ(length(run.openDataSet("extremes/max_radius")), 0u);
  EXPECT_EQ(length(run.openDataSet("warnings")), 0u);
}

TEST_F(ResultHdf5, NamesThatAreNotHdf5LinkNamesAreEscaped) {
  core::RunResult result = synthetic_result();
  result.orbits[0].element = "a/b%c";
  write_run_file(file_, synthetic_scene(), result);
  H5::H5File file(file_.string(), H5F_ACC_RDONLY);
  EXPECT_TRUE(file.nameExists("runs/0/orbit/a%2Fb%25c"));
}

TEST_F(ResultHdf5, SuccessLeavesOnlyTheFinalFile) {
  write_run_file(file_, synthetic_scene(), synthetic_result());
  EXPECT_EQ(dir_.entries(), std::vector<std::string>{"run.h5"});
}

TEST_F(ResultHdf5, FailureLeavesNoFile) {
  EXPECT_THROW(write_file_atomically(file_,
                                     [](H5::H5File& file) {
                                       write_scene(file, synthetic_scene());
                                       throw std::runtime_error("boom");
                                     }),
               std::runtime_error);
  EXPECT_TRUE(dir_.entries().empty());
}

TEST_F(ResultHdf5, Hdf5ErrorsBecomeRuntimeErrorsAndLeaveNoFile) {
  try {
    write_file_atomically(file_, [](H5::H5File& file) {
      file.createGroup("runs");
      file.createGroup("runs");  // exists: HDF5 throws
    });
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(testing::contains_ignoring_case(e.what(), "HDF5 error writing")) << e.what();
  }
  EXPECT_TRUE(dir_.entries().empty());
}

TEST_F(ResultHdf5, FailureKeepsTheExistingFile) {
  write_run_file(file_, synthetic_scene(), synthetic_result());
  EXPECT_THROW(write_file_atomically(file_, [](H5::H5File&) { throw std::runtime_error("boom"); }),
               std::runtime_error);
  EXPECT_EQ(dir_.entries(), std::vector<std::string>{"run.h5"});
  H5::H5File file(file_.string(), H5F_ACC_RDONLY);
  H5::Group run = file.openGroup("runs/0");
  EXPECT_EQ(double_attribute(run, "speed_rpm"), testing::kSpeedRpm);
}

TEST_F(ResultHdf5, SuccessReplacesTheExistingFile) {
  write_run_file(file_, synthetic_scene(), synthetic_result());
  core::RunResult faster = synthetic_result();
  faster.speed_rpm = 4600.0;
  write_run_file(file_, synthetic_scene(), faster);
  EXPECT_EQ(dir_.entries(), std::vector<std::string>{"run.h5"});
  H5::H5File file(file_.string(), H5F_ACC_RDONLY);
  H5::Group run = file.openGroup("runs/0");
  EXPECT_EQ(double_attribute(run, "speed_rpm"), 4600.0);
}

TEST_F(ResultHdf5, MissingDirectoryIsAnError) {
  EXPECT_THROW(
      write_run_file(dir_.path() / "no" / "such" / "run.h5", synthetic_scene(), synthetic_result()),
      std::runtime_error);
  EXPECT_TRUE(dir_.entries().empty());
}

}  // namespace
}  // namespace rotordem::api
