// Annotations that make the result files readable by generic tools (xarray, netCDF-4, Panoply):
// UDUNITS-2 units, a `long_name` on every dataset, the reference frame of x/y, and HDF5
// dimension scales (H5DS, the HDF5 high-level library) so that netCDF-4 readers see named
// dimensions: `t` in every series group, `speed_rpm` in /sweep and /sweep/bifurcation,
// `element` in extremes, `dof` and `contact_pair` in final_state.
//
// The writers (api/result_hdf5.cc, api/sweep_output.cc) write the datasets and then call
// annotate_*() on the finished group: the annotation walks what is there, so a new series or
// column gets a dimension scale and a (generic) long_name without edits here. Units go through
// udunits() in write_array (api/detail/hdf5_util.h). Callers hold api::hdf5_mutex().
#pragma once

#include <hdf5_hl.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <H5Cpp.h>

namespace rotordem::api::detail {

// The frame every x/y (position, velocity, force component) of a result is given in.
inline constexpr std::string_view kReferenceFrame =
    "inertial (non-rotating) frame of the scene: x, y in the plane normal to the shaft axis, "
    "origin and axes as in the scene (initial_position, gravity), positive rotation from +x "
    "towards +y; centre coordinates are absolute, not relative to the housing";

// The UDUNITS-2 spelling of a unit of the writers' tables ("-" there means dimensionless).
inline std::string udunits(std::string_view unit) {
  if (unit == "-" || unit == "length scale") return "1";
  if (unit == "rev") return "revolution";
  if (unit == "1/rev") return "revolution-1";
  return std::string(unit);
}

inline void replace_string_attribute(H5::H5Object& object, const std::string& name,
                                     const std::string& value) {
  if (object.attrExists(name)) object.removeAttr(name);
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  H5::Attribute attribute = object.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  attribute.write(type, value);
}

inline void set_long_name(H5::H5Object& object, const std::string& text) {
  replace_string_attribute(object, "long_name", text);
}

inline void throw_if_h5ds_failed(herr_t status, std::string_view what, const std::string& name) {
  if (status < 0) throw std::runtime_error(std::string(what) + " failed for " + name);
}

// Marks `dataset` as the dimension scale named `dimension` (netCDF: a coordinate variable when
// the name equals the dataset's own name).
inline void make_dimension_scale(H5::DataSet& dataset, const std::string& dimension) {
  throw_if_h5ds_failed(H5DSset_scale(dataset.getId(), dimension.c_str()), "H5DSset_scale",
                       dimension);
}

inline void attach_dimension_scale(H5::DataSet& dataset, H5::DataSet& scale,
                                   const std::string& name) {
  throw_if_h5ds_failed(H5DSattach_scale(dataset.getId(), scale.getId(), 0), "H5DSattach_scale",
                       name);
}

inline hsize_t length_1d(const H5::DataSet& dataset) {
  const H5::DataSpace space = dataset.getSpace();
  if (space.getSimpleExtentNdims() != 1) return 0;
  hsize_t n = 0;
  space.getSimpleExtentDims(&n);
  return n;
}

inline std::vector<std::string> child_names(const H5::Group& group, H5G_obj_t type) {
  std::vector<std::string> names;
  const hsize_t n = group.getNumObjs();
  for (hsize_t i = 0; i < n; ++i) {
    if (group.getObjTypeByIdx(i) == type) names.push_back(group.getObjnameByIdx(i));
  }
  return names;
}

// Makes `scale_name` the dimension scale of the group and attaches it to every other 1-D
// dataset of the same length. Returns false when the group has no such dataset.
inline bool attach_group_scale(H5::Group& group, const std::string& scale_name) {
  if (!group.nameExists(scale_name)) return false;
  H5::DataSet scale = group.openDataSet(scale_name);
  make_dimension_scale(scale, scale_name);
  const hsize_t n = length_1d(scale);
  for (const std::string& name : child_names(group, H5G_DATASET)) {
    if (name == scale_name) continue;
    H5::DataSet dataset = group.openDataSet(name);
    if (length_1d(dataset) == n) attach_dimension_scale(dataset, scale, name);
  }
  return true;
}

// A dataset that is its own dimension (a netCDF coordinate variable), e.g. a list of names.
inline void make_own_dimension(H5::Group& group, const std::string& name) {
  H5::DataSet dataset = group.openDataSet(name);
  make_dimension_scale(dataset, name);
}

// An index dataset 0 .. n-1 as the dimension scale `name` of the datasets `attached`.
inline void write_index_scale(H5::Group& group, const std::string& name, hsize_t n,
                              const std::string& long_name,
                              const std::vector<std::string>& attached) {
  std::vector<std::int64_t> index(n);
  std::iota(index.begin(), index.end(), std::int64_t{0});
  const hsize_t dims[1] = {n};
  H5::DataSet scale = group.createDataSet(name, H5::PredType::STD_I64LE, H5::DataSpace(1, dims));
  if (n > 0) scale.write(index.data(), H5::PredType::NATIVE_INT64);
  replace_string_attribute(scale, "units", "1");
  set_long_name(scale, long_name);
  make_dimension_scale(scale, name);
  for (const std::string& a : attached) {
    if (!group.nameExists(a)) continue;
    H5::DataSet dataset = group.openDataSet(a);
    if (length_1d(dataset) == n) attach_dimension_scale(dataset, scale, a);
  }
}

struct LongName {
  std::string_view column;
  std::string_view text;  // "{}" is replaced by the series' element or pair name
};

inline std::string fill_subject(std::string_view text, std::string_view subject) {
  std::string out(text);
  const std::size_t at = out.find("{}");
  if (at != std::string::npos) out.replace(at, 2, subject);
  return out;
}

// The long_name of `column` from `table`, else a generic one built from the column name.
inline std::string long_name_of(const std::vector<LongName>& table, std::string_view column,
                                std::string_view subject) {
  for (const LongName& entry : table) {
    if (entry.column == column) return fill_subject(entry.text, subject);
  }
  std::string words(column);
  std::replace(words.begin(), words.end(), '_', ' ');
  return subject.empty() ? words : words + " of " + std::string(subject);
}

inline const std::vector<LongName>& trajectory_long_names() {
  static const std::vector<LongName> table = {
      {"t", "time"},
      {"x", "x coordinate of the centre of {}"},
      {"y", "y coordinate of the centre of {}"},
      {"vx", "x velocity of the centre of {}"},
      {"vy", "y velocity of the centre of {}"},
      {"spin_angle", "spin angle of {}"},
      {"spin_rate", "spin rate of {}"}};
  return table;
}

inline const std::vector<LongName>& poincare_long_names() {
  static const std::vector<LongName> table = {
      {"t", "time of the once-per-revolution section"},
      {"x", "x coordinate of the centre of {} on the Poincare section"},
      {"y", "y coordinate of the centre of {} on the Poincare section"},
      {"vx", "x velocity of the centre of {} on the Poincare section"},
      {"vy", "y velocity of the centre of {} on the Poincare section"}};
  return table;
}

inline const std::vector<LongName>& contact_long_names() {
  static const std::vector<LongName> table = {
      {"t", "time"},
      {"normal_force", "normal contact force of the pair {}"},
      {"tangential_force", "tangential (friction) contact force of the pair {}"},
      {"penetration", "penetration (overlap) of the pair {}"},
      {"phase", "contact phase code of the pair {} (0 separated, 1 stick, 2 slip)"}};
  return table;
}

inline const std::vector<LongName>& bearing_long_names() {
  static const std::vector<LongName> table = {
      {"t", "time"},
      {"force_x", "x component of the oil-film force on the journal of {}"},
      {"force_y", "y component of the oil-film force on the journal of {}"},
      {"eccentricity", "eccentricity ratio e/C of {}"}};
  return table;
}

inline const std::vector<LongName>& run_long_names() {
  static const std::vector<LongName> table = {
      {"warnings", "warnings of the run"},
      {"element", "element name"},
      {"max_radius", "largest distance of the element centre from the origin"},
      {"min_x", "smallest x coordinate of the element centre"},
      {"max_x", "largest x coordinate of the element centre"},
      {"min_y", "smallest y coordinate of the element centre"},
      {"max_y", "largest y coordinate of the element centre"},
      {"q", "generalized coordinates at the end of the run (core/model/state.h order)"},
      {"v", "generalized velocities at the end of the run"},
      {"v_half", "half-step velocities v(t - dt/2) at the end of the run (leapfrog family)"},
      {"contact_tangential_force", "tangential spring force of each contact pair at the end"},
      {"contact_in_contact", "1 when the contact pair is closed at the end of the run"}};
  return table;
}

inline const std::vector<LongName>& sweep_long_names() {
  static const std::vector<LongName> table = {
      {"speed_rpm", "shaft speed"},
      {"regime", "motion regime (period-N, quasi-periodic, chaotic, diverged)"},
      {"period", "period of the Poincare map in revolutions (0: not periodic)"},
      {"confidence", "confidence of the regime classification"},
      {"lyapunov_per_revolution", "largest Lyapunov exponent per revolution"},
      {"lyapunov_standard_error", "standard error of the largest Lyapunov exponent"},
      {"zero_one_k", "0-1 test for chaos, K statistic"},
      {"transient_revolutions", "revolutions discarded as transient"},
      {"transient_converged", "1 when the Poincare map converged before the transient cap"},
      {"length_scale", "length scale of the nondimensional state (clearance)"},
      {"observed_element", "element whose Poincare points are classified"},
      {"analysis_json", "per-speed analysis as JSON (sweep_summary_json)"},
      {"run_index", "run index k of /runs/<k>"},
      {"x", "x coordinate of the observed element on the Poincare section"},
      {"y", "y coordinate of the observed element on the Poincare section"},
      {"vx", "x velocity of the observed element on the Poincare section"},
      {"vy", "y velocity of the observed element on the Poincare section"}};
  return table;
}

inline void set_long_names(H5::Group& group, const std::vector<LongName>& table,
                           std::string_view subject) {
  for (const std::string& name : child_names(group, H5G_DATASET)) {
    H5::DataSet dataset = group.openDataSet(name);
    if (dataset.attrExists("long_name")) continue;  // e.g. an index scale written here
    set_long_name(dataset, long_name_of(table, name, subject));
  }
}

inline bool is_xy_column(std::string_view name) {
  return name == "x" || name == "y" || name == "vx" || name == "vy" || name == "force_x" ||
         name == "force_y";
}

inline void set_reference_frame(H5::Group& group) {
  bool any = false;
  for (const std::string& name : child_names(group, H5G_DATASET)) {
    if (!is_xy_column(name)) continue;
    H5::DataSet dataset = group.openDataSet(name);
    replace_string_attribute(dataset, "reference_frame", std::string(kReferenceFrame));
    any = true;
  }
  if (any) replace_string_attribute(group, "reference_frame", std::string(kReferenceFrame));
}

// orbit/<element>, poincare/<element>, contacts/<pair>, bearings/<pair>: `t` is the dimension.
inline void annotate_series_groups(H5::Group& parent, const std::vector<LongName>& table) {
  for (const std::string& name : child_names(parent, H5G_GROUP)) {
    H5::Group series = parent.openGroup(name);
    set_long_names(series, table, name);
    set_reference_frame(series);
    attach_group_scale(series, "t");
  }
}

// One run group (/runs/<k>) as written by write_run().
inline void annotate_run_group(H5::Group& run) {
  const auto sub = [&](const char* name, const std::vector<LongName>& table) {
    if (!run.nameExists(name)) return;
    H5::Group group = run.openGroup(name);
    annotate_series_groups(group, table);
  };
  sub("orbit", trajectory_long_names());
  sub("poincare", poincare_long_names());
  sub("contacts", contact_long_names());
  sub("bearings", bearing_long_names());
  if (run.nameExists("warnings")) make_own_dimension(run, "warnings");
  set_long_names(run, run_long_names(), "");
  if (run.nameExists("extremes")) {
    H5::Group extremes = run.openGroup("extremes");
    set_long_names(extremes, run_long_names(), "");
    attach_group_scale(extremes, "element");
  }
  if (run.nameExists("final_state")) {
    H5::Group state = run.openGroup("final_state");
    const auto n_of = [&](const char* name) {
      return state.nameExists(name) ? length_1d(state.openDataSet(name)) : hsize_t{0};
    };
    write_index_scale(state, "dof", n_of("q"),
                      "index of the generalized coordinate (core/model/state.h: x, y per translating "
                      "element, then spin angles)",
                      {"q", "v", "v_half"});
    write_index_scale(state, "contact_pair", n_of("contact_tangential_force"),
                      "index of the model's contact pair",
                      {"contact_tangential_force", "contact_in_contact"});
    // v_half is empty for Runge-Kutta methods: a dimension of its own (length 0).
    if (state.nameExists("v_half") && n_of("v_half") != n_of("q")) {
      make_own_dimension(state, "v_half");
    }
    set_long_names(state, run_long_names(), "");
  }
}

// The /sweep group and its bifurcation/ subgroup: `speed_rpm` is the dimension of both (in
// bifurcation/ one row per Poincare point, so the speed repeats).
inline void annotate_sweep_group(H5::Group& sweep) {
  set_long_names(sweep, sweep_long_names(), "");
  attach_group_scale(sweep, "speed_rpm");
  if (sweep.nameExists("bifurcation")) {
    H5::Group b = sweep.openGroup("bifurcation");
    set_long_names(b, sweep_long_names(), "");
    set_reference_frame(b);
    attach_group_scale(b, "speed_rpm");
  }
}

// The file's JSON datasets.
inline void annotate_root(H5::Group& root) {
  if (root.nameExists("scene")) {
    H5::DataSet scene = root.openDataSet("scene");
    set_long_name(scene, "scene description as JSON (api::scene_to_json)");
  }
  if (root.nameExists("job")) {
    H5::DataSet job = root.openDataSet("job");
    set_long_name(job, "job document as submitted (JSON)");
  }
}

}  // namespace rotordem::api::detail
