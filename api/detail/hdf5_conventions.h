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
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <H5Cpp.h>

namespace rotordem::api::detail {

// The frame every x/y (position, velocity, force component) of a result is given in.
inline constexpr std::string_view kReferenceFrame =
    "inertial (non-rotating) scene frame: x, y normal to the shaft axis, origin and axes of the "
    "scene; absolute, not relative to the housing";

// The UDUNITS-2 spelling of a unit of the writers' tables ("-" there means dimensionless).
inline std::string udunits(std::string_view unit) {
  if (unit == "-" || unit == "length scale") return "1";
  if (unit == "rev") return "revolution";
  if (unit == "1/rev") return "revolution-1";
  return std::string(unit);
}

// A new scalar UTF-8 string attribute (the object must not have one of that name).
inline void add_string_attribute(H5::H5Object& object, const std::string& name,
                                 const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  H5::Attribute attribute = object.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  attribute.write(type, value);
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

// The names of the children of `group` of one kind (H5O_TYPE_DATASET, H5O_TYPE_GROUP), in
// name order: one link iteration plus a basic object-info lookup per link.
inline std::vector<std::string> child_names(const H5::Group& group, H5O_type_t type) {
  std::vector<std::string> names;
  const auto collect = [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
  };
  hsize_t index = 0;
  if (H5Literate(group.getId(), H5_INDEX_NAME, H5_ITER_INC, &index, collect, &names) < 0) {
    throw std::runtime_error("H5Literate failed");
  }
  std::vector<std::string> kept;
  for (const std::string& name : names) {
    H5O_info_t info;
    if (H5Oget_info_by_name2(group.getId(), name.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) {
      throw std::runtime_error("H5Oget_info_by_name failed for " + name);
    }
    if (info.type == type) kept.push_back(name);
  }
  return kept;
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
  add_string_attribute(scale, "units", "1");
  add_string_attribute(scale, "long_name", long_name);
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

inline bool is_xy_column(std::string_view name) {
  return name == "x" || name == "y" || name == "vx" || name == "vy" || name == "force_x" ||
         name == "force_y";
}

// What annotate_datasets() adds to the datasets of one group.
struct GroupAnnotation {
  const std::vector<LongName>* long_names = nullptr;
  std::string subject;                 // element or pair name for "{}"
  std::string scale;                   // dataset made the group's dimension scale ("": none)
  std::vector<std::string> own_scale;  // datasets that are their own dimension
  bool reference_frame = false;        // x/y columns (and the group) state the frame
};

// One pass over the group's datasets (each opened once): long_name (unless it has one:
// the index scales), reference_frame on x/y columns, the dimension scale attached to every
// other 1-D dataset of its length.
inline void annotate_datasets(H5::Group& group, const GroupAnnotation& a,
                              const std::vector<std::string>& has_long_name = {}) {
  const std::vector<std::string> names = child_names(group, H5O_TYPE_DATASET);
  const auto contains = [](const std::vector<std::string>& list, const std::string& x) {
    return std::find(list.begin(), list.end(), x) != list.end();
  };
  std::optional<H5::DataSet> scale;
  hsize_t scale_length = 0;
  if (!a.scale.empty() && contains(names, a.scale)) {
    scale = group.openDataSet(a.scale);
    make_dimension_scale(*scale, a.scale);
    scale_length = length_1d(*scale);
  }
  bool any_xy = false;
  for (const std::string& name : names) {
    H5::DataSet dataset = name == a.scale && scale ? *scale : group.openDataSet(name);
    if (!contains(has_long_name, name)) {
      add_string_attribute(dataset, "long_name", long_name_of(*a.long_names, name, a.subject));
    }
    if (a.reference_frame && is_xy_column(name)) {
      add_string_attribute(dataset, "reference_frame", std::string(kReferenceFrame));
      any_xy = true;
    }
    if (contains(a.own_scale, name)) {
      make_dimension_scale(dataset, name);
    } else if (scale && name != a.scale && length_1d(dataset) == scale_length) {
      attach_dimension_scale(dataset, *scale, name);
    }
  }
  if (any_xy) add_string_attribute(group, "reference_frame", std::string(kReferenceFrame));
}

// orbit/<element>, poincare/<element>, contacts/<pair>, bearings/<pair>: `t` is the dimension.
inline void annotate_series_groups(H5::Group& parent, const std::vector<LongName>& table) {
  for (const std::string& name : child_names(parent, H5O_TYPE_GROUP)) {
    H5::Group series = parent.openGroup(name);
    annotate_datasets(series, {&table, name, "t", {}, true});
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
  annotate_datasets(run, {&run_long_names(), "", "", {"warnings"}, false});
  if (run.nameExists("extremes")) {
    H5::Group extremes = run.openGroup("extremes");
    annotate_datasets(extremes, {&run_long_names(), "", "element", {}, false});
  }
  if (run.nameExists("final_state")) {
    H5::Group state = run.openGroup("final_state");
    const auto n_of = [&](const char* name) {
      return state.nameExists(name) ? length_1d(state.openDataSet(name)) : hsize_t{0};
    };
    const hsize_t num_dof = n_of("q");
    write_index_scale(state, "dof", num_dof,
                      "index of the generalized coordinate (core/model/state.h: x, y per "
                      "translating element, then spin angles)",
                      {"q", "v", "v_half"});
    write_index_scale(state, "contact_pair", n_of("contact_tangential_force"),
                      "index of the model's contact pair",
                      {"contact_tangential_force", "contact_in_contact"});
    // v_half is empty for Runge-Kutta methods: then a dimension of its own (length 0).
    std::vector<std::string> own;
    if (state.nameExists("v_half") && n_of("v_half") != num_dof) own.push_back("v_half");
    annotate_datasets(state, {&run_long_names(), "", "", own, false}, {"dof", "contact_pair"});
  }
}

// The /sweep group and its bifurcation/ subgroup: `speed_rpm` is the dimension of both (in
// bifurcation/ one row per Poincare point, so the speed repeats).
inline void annotate_sweep_group(H5::Group& sweep) {
  annotate_datasets(sweep, {&sweep_long_names(), "", "speed_rpm", {}, false});
  if (sweep.nameExists("bifurcation")) {
    H5::Group b = sweep.openGroup("bifurcation");
    annotate_datasets(b, {&sweep_long_names(), "", "speed_rpm", {}, true});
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
