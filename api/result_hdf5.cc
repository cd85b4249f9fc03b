#include "api/result_hdf5.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <system_error>
#include <tuple>
#include <vector>

#include "api/detail/hdf5_util.h"
#include "api/detail/result_fields.h"
#include "api/scene_json.h"
#include "api/version.h"

namespace rotordem::api {

namespace {

namespace fs = std::filesystem;
using detail::set_attribute;
using detail::string_type;
using detail::write_array;
using detail::write_string_attribute;
using detail::write_string_dataset;

constexpr int kSceneJsonIndent = 2;                 // readable in h5dump

// q, v and v_half mix lengths and angles, so they carry no single `units` attribute.
constexpr std::string_view kStateComment =
    "mixed units, per generalized coordinate (core/model/state.h): m for the x, y of translating "
    "elements, rad for spin angles (v, v_half: m/s and rad/s)";

// An element or pair name as an HDF5 link name: '/' separates path components and a leading
// '.' could form "." or "..", so they (and the escape character) are percent-escaped.
std::string h5_name(std::string_view name) {
  std::string out;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '%') {
      out += "%25";
    } else if (c == '/') {
      out += "%2F";
    } else if (c == '.' && i == 0) {
      out += "%2E";
    } else {
      out += c;
    }
  }
  return out;
}

H5::Group open_or_create_group(H5::Group& parent, const std::string& name) {
  return parent.nameExists(name) ? parent.openGroup(name) : parent.createGroup(name);
}

// Writes the scalars that `for_each` visits as attributes of `object`, and their units as the
// JSON string attribute "attribute_units" ({"name": "unit", ...}).
template <class ForEach>
void write_attributes(H5::H5Object& object, ForEach for_each) {
  nlohmann::json units = nlohmann::json::object();
  for_each([&](std::string_view name, std::string_view unit, const auto& value) {
    set_attribute(object, name, value);
    if (!unit.empty()) units[std::string(name)] = detail::udunits(unit);
  });
  set_attribute(object, "attribute_units", units.dump());
}

// One dataset per column with its units attribute (and the names of a coded column's codes).
template <class S>
void write_columns(H5::Group& group, const S& series) {
  core::for_each_column(series, [&](const core::ColumnInfo& column, const auto& values) {
    H5::DataSet dataset = write_array(group, column.name, values, column.unit);
    const std::vector<std::string_view> codes = detail::column_codes(column.codes);
    if (!codes.empty()) write_string_attribute(dataset, "codes", {codes.begin(), codes.end()});
  });
}

// /runs/<k>/<group>/<name>/<column> for every series of the registry (core/run/series.h).
void write_series(H5::Group& run, const core::RunResult& result) {
  core::for_each_series(result, [&](const core::SeriesInfo& info, const auto& all) {
    H5::Group parent = run.createGroup(std::string(info.hdf5_group));
    for (const auto& series : all) {
      H5::Group group = parent.createGroup(h5_name(core::series_name(series)));
      write_columns(group, series);
    }
  });
}

// Rub statistics as attributes of the contact's group (created when its series is not stored).
void write_rub_statistics(H5::Group& run, const core::RunResult& result) {
  H5::Group contacts =
      run.openGroup(std::string(core::series_info(core::SeriesKind::contacts).hdf5_group));
  for (const core::RubStats& rub : result.rub) {
    H5::Group group = open_or_create_group(contacts, h5_name(rub.name));
    write_attributes(group, [&](auto f) { detail::for_each_field(rub, f); });
  }
}

// One dataset per field of ElementExtremes, indexed like the `element` dataset.
void write_extremes(H5::Group& group, const std::vector<core::ElementExtremes>& extremes) {
  std::vector<std::tuple<std::string_view, std::string_view, std::vector<double>>> columns;
  detail::for_each_field(core::ElementExtremes{},
                         [&](std::string_view name, std::string_view unit, double) {
                           columns.emplace_back(name, unit, std::vector<double>{});
                         });
  std::vector<std::string> elements;
  for (const core::ElementExtremes& e : extremes) {
    elements.push_back(e.element);
    std::size_t k = 0;
    detail::for_each_field(e, [&](std::string_view, std::string_view, double value) {
      std::get<2>(columns[k++]).push_back(value);
    });
  }
  write_string_dataset(group, "element", elements);
  for (const auto& [name, unit, values] : columns) write_array(group, name, values, unit);
}

void write_final_state(H5::Group& group, const core::State& state) {
  write_attributes(group, [&](auto f) {
    f("t", "s", state.t);
    f("step", "-", state.step);
  });
  const auto write_coordinates = [&](std::string_view name, const Eigen::VectorXd& v) {
    H5::DataSet dataset =
        write_array(group, name, v.data(), static_cast<std::size_t>(v.size()), "");
    set_attribute(dataset, "comment", std::string(kStateComment));
  };
  write_coordinates("q", state.q);
  write_coordinates("v", state.v);
  write_coordinates("v_half", state.v_half);
  std::vector<double> tangential_force;
  std::vector<std::int8_t> in_contact;
  for (const core::ContactHistory& c : state.contacts) {
    tangential_force.push_back(c.tangential_force);
    in_contact.push_back(c.in_contact ? 1 : 0);
  }
  write_array(group, "contact_tangential_force", tangential_force, "N");
  write_array(group, "contact_in_contact", in_contact, "-");
}

std::string utc_now_iso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

void write_file_attributes(H5::H5File& file) {
  set_attribute(file, "format", std::string(kResultFormat));
  set_attribute(file, "format_version", kResultFormatVersion);
  set_attribute(file, "rotordem_version", std::string(rotordem_version()));
  set_attribute(file, "created", utc_now_iso8601());
}

fs::path temporary_name(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  return path.parent_path() / ("." + path.filename().string() + ".tmp." + std::to_string(getpid()) +
                               "." + std::to_string(counter++));
}

void fsync_path(const fs::path& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "open " + path.string());
  const int rc = ::fsync(fd);
  const int fsync_errno = errno;
  ::close(fd);
  // Some file systems cannot fsync a directory (EINVAL); the rename is then as durable as
  // they allow.
  if (rc != 0 && !(directory && fsync_errno == EINVAL)) {
    throw std::system_error(fsync_errno, std::generic_category(), "fsync " + path.string());
  }
}

}  // namespace

std::mutex& hdf5_mutex() {
  static std::mutex mutex;
  return mutex;
}

namespace {

// Bytes of the core driver's memory buffer are grown by this much at a time.
constexpr std::size_t kCoreDriverIncrement = std::size_t{4} << 20;

// The whole file as bytes: built in memory by HDF5's core driver (no backing store), so that
// HDF5 never sees a disk error. A failed write to disk through HDF5's own driver leaves the file
// open inside the library with dirty metadata it cannot flush; H5close at exit then crashes in
// H5F__close_cb. Here every disk error is an errno of write() or fsync().
std::vector<char> file_image(const fs::path& name, const std::function<void(H5::H5File&)>& fill) {
  H5::FileAccPropList access;
  if (H5Pset_fapl_core(access.getId(), kCoreDriverIncrement, /*backing_store=*/0) < 0) {
    throw std::runtime_error("HDF5: cannot set up the in-memory file driver");
  }
  H5::H5File file(name.string(), H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, access);
  write_file_attributes(file);
  fill(file);
  file.flush(H5F_SCOPE_GLOBAL);
  const ssize_t size = H5Fget_file_image(file.getId(), nullptr, 0);
  if (size < 0) throw std::runtime_error("HDF5: cannot size the file image");
  std::vector<char> image(static_cast<std::size_t>(size));
  if (H5Fget_file_image(file.getId(), image.data(), image.size()) != size) {
    throw std::runtime_error("HDF5: cannot copy the file image");
  }
  file.close();
  return image;
}

void write_all(int fd, const std::vector<char>& bytes, const fs::path& path) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::system_error(errno, std::generic_category(), "write " + path.string());
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

void write_file_atomically(const fs::path& path, const std::function<void(H5::H5File&)>& fill) {
  const fs::path temporary = temporary_name(path);
  std::vector<char> image;
  {
    const std::lock_guard<std::mutex> lock(hdf5_mutex());
    try {
      image = file_image(temporary, fill);
    } catch (const H5::Exception& e) {
      throw std::runtime_error("HDF5 error writing " + path.string() + ": " + e.getDetailMsg() +
                               " (" + e.getFuncName() + ")");
    }
  }
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "create " + temporary.string());
  bool open = true;
  try {
    write_all(fd, image, temporary);
    if (::fsync(fd) != 0) {
      throw std::system_error(errno, std::generic_category(), "fsync " + temporary.string());
    }
    open = false;  // closed even when close() fails: never close it twice
    if (::close(fd) != 0) {
      throw std::system_error(errno, std::generic_category(), "close " + temporary.string());
    }
  } catch (...) {
    if (open) ::close(fd);
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw std::system_error(ec, "rename " + temporary.string() + " to " + path.string());
  }
  const fs::path directory = path.parent_path();
  fsync_path(directory.empty() ? fs::path(".") : directory, /*directory=*/true);
}

void write_scene(H5::Group& root, const core::Scene& scene) {
  const H5::StrType type = string_type();
  H5::DataSet dataset = root.createDataSet("scene", type, H5::DataSpace(H5S_SCALAR));
  dataset.write(scene_to_json(scene).dump(kSceneJsonIndent), type);
  set_attribute(dataset, "content_type", std::string("application/json"));
  detail::annotate_root(root);
}

H5::Group create_run_group(H5::Group& root, std::size_t k) {
  H5::Group runs = open_or_create_group(root, "runs");
  return runs.createGroup(std::to_string(k));
}

void write_run(H5::Group& run, const core::RunResult& result) {
  write_attributes(run, [&](auto f) {
    detail::for_each_summary_field(result, f);
    if (result.status != core::RunStatus::diverged && result.status != core::RunStatus::step_limit) {
      return;
    }
    detail::for_each_field(result.divergence,
                           [&](std::string_view name, std::string_view unit, const auto& value) {
                             f("divergence_" + std::string(name), unit, value);
                           });
  });
  write_string_dataset(run, "warnings", result.warnings);

  write_series(run, result);
  write_rub_statistics(run, result);
  H5::Group extremes = run.createGroup("extremes");
  write_extremes(extremes, result.extremes);
  H5::Group final_state = run.createGroup("final_state");
  write_final_state(final_state, result.final_state);
  detail::annotate_run_group(run);
}

void write_run_file(const fs::path& path, const core::Scene& scene, const core::RunResult& result) {
  write_file_atomically(path, [&](H5::H5File& file) {
    write_scene(file, scene);
    H5::Group run = create_run_group(file, 0);
    write_run(run, result);
  });
}

}  // namespace rotordem::api
