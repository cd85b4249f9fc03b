#include "server/http/result_files.h"

#include <H5Cpp.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "api/result_hdf5.h"
#include "server/http/gzip.h"
#include "server/http/problem.h"

namespace rotordem::server {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

[[noreturn]] void throw_errno(const std::string& what) {
  throw std::system_error(errno, std::generic_category(), what);
}

void fsync_directory(const fs::path& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw_errno("open " + directory.string());
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  // Some file systems cannot fsync a directory (EINVAL): the rename is as durable as they allow.
  if (rc != 0 && saved != EINVAL) {
    errno = saved;
    throw_errno("fsync " + directory.string());
  }
}

// HDF5 link names of element and pair names are escaped by api/result_hdf5.cc ('%', '/' and
// a leading '.' as %25, %2F, %2E); this undoes it.
std::string unescape_h5_name(std::string_view name) {
  std::string out;
  for (std::size_t i = 0; i < name.size(); ++i) {
    unsigned value = 0;
    if (name[i] == '%' && i + 2 < name.size()) {
      const auto [ptr, ec] = std::from_chars(name.data() + i + 1, name.data() + i + 3, value, 16);
      if (ec == std::errc() && ptr == name.data() + i + 3) {
        out += static_cast<char>(value);
        i += 2;
        continue;
      }
    }
    out += name[i];
  }
  return out;
}

std::string read_string_attribute(const H5::H5Object& object, const char* name) {
  if (!object.attrExists(name)) return {};
  const H5::Attribute attribute = object.openAttribute(name);
  H5std_string value;
  attribute.read(attribute.getStrType(), value);
  return value;
}

std::vector<std::string> read_string_array_attribute(const H5::H5Object& object, const char* name) {
  if (!object.attrExists(name)) return {};
  const H5::Attribute attribute = object.openAttribute(name);
  const H5::DataSpace space = attribute.getSpace();
  if (space.getSimpleExtentNdims() != 1) return {};
  hsize_t n = 0;
  space.getSimpleExtentDims(&n);
  const H5::StrType type = attribute.getStrType();
  if (!type.isVariableStr()) return {};
  std::vector<char*> pointers(n, nullptr);
  attribute.read(type, pointers.data());
  std::vector<std::string> values;
  for (char* p : pointers) values.emplace_back(p != nullptr ? p : "");
  H5::DataSet::vlenReclaim(pointers.data(), type, space);
  return values;
}

std::optional<double> read_double_attribute(const H5::H5Object& object, const char* name) {
  if (!object.attrExists(name)) return std::nullopt;
  const H5::Attribute attribute = object.openAttribute(name);
  if (attribute.getTypeClass() != H5T_FLOAT && attribute.getTypeClass() != H5T_INTEGER) {
    return std::nullopt;
  }
  double value = 0.0;
  attribute.read(H5::PredType::NATIVE_DOUBLE, &value);
  return value;
}

// Rows of a 1-D dataset of `total` samples selected by start and stride.
std::uint64_t available_rows(std::uint64_t total, std::uint64_t start, std::uint64_t stride) {
  if (start >= total) return 0;
  return (total - start + stride - 1) / stride;
}

// Reads `rows` samples start, start + stride, ... of a 1-D dataset (a hyperslab selection).
template <class T>
std::vector<T> read_hyperslab(const H5::DataSet& dataset, const H5::PredType& memory_type,
                              std::uint64_t start, std::uint64_t rows, std::uint64_t stride) {
  std::vector<T> values(rows);
  if (rows == 0) return values;
  H5::DataSpace file_space = dataset.getSpace();
  const hsize_t offset[1] = {start};
  const hsize_t count[1] = {rows};
  const hsize_t step[1] = {stride};
  file_space.selectHyperslab(H5S_SELECT_SET, count, offset, step);
  const H5::DataSpace memory_space(1, count);
  dataset.read(values.data(), memory_type, memory_space, file_space);
  return values;
}

std::string group_name(SeriesKind kind) {
  return std::string(core::series_info(kind).hdf5_group);
}

struct SeriesGroup {
  std::string name;  // unescaped
  H5::Group group;
  std::uint64_t total = 0;  // samples (length of the first 1-D dataset, `t`)
};

std::uint64_t dataset_length(const H5::DataSet& dataset) {
  const H5::DataSpace space = dataset.getSpace();
  if (space.getSimpleExtentNdims() != 1) return 0;
  hsize_t n = 0;
  space.getSimpleExtentDims(&n);
  return n;
}

json read_series(const SeriesGroup& series, std::uint64_t start, std::uint64_t rows,
                 std::uint64_t stride) {
  json columns = json::object();
  const hsize_t n = series.group.getNumObjs();
  for (hsize_t i = 0; i < n; ++i) {
    if (series.group.getObjTypeByIdx(i) != H5G_DATASET) continue;
    const std::string column = series.group.getObjnameByIdx(i);
    const H5::DataSet dataset = series.group.openDataSet(column);
    if (dataset_length(dataset) != series.total) continue;  // not a column of this series
    json entry = {{"unit", read_string_attribute(dataset, "units")}};
    if (dataset.getTypeClass() == H5T_INTEGER) {
      entry["values"] =
          read_hyperslab<std::int64_t>(dataset, H5::PredType::NATIVE_INT64, start, rows, stride);
    } else if (dataset.getTypeClass() == H5T_FLOAT) {
      // Non-finite samples become null (JSON has no NaN).
      entry["values"] =
          read_hyperslab<double>(dataset, H5::PredType::NATIVE_DOUBLE, start, rows, stride);
    } else {
      continue;
    }
    const std::vector<std::string> codes = read_string_array_attribute(dataset, "codes");
    if (!codes.empty()) entry["codes"] = codes;
    columns[column] = std::move(entry);
  }
  return columns;
}

}  // namespace

fs::path job_directory(const fs::path& jobs_dir, const std::string& id) { return jobs_dir / id; }

void write_file_durably(const fs::path& path, std::string_view bytes) {
  static std::atomic<unsigned> counter{0};
  const fs::path temporary =
      path.parent_path() / ("." + path.filename().string() + ".tmp." + std::to_string(getpid()) +
                            "." + std::to_string(counter++));
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw_errno("create " + temporary.string());
  const auto fail = [&](const std::string& what) {
    const int saved = errno;
    ::close(fd);
    ::unlink(temporary.c_str());
    errno = saved;
    throw_errno(what + " " + temporary.string());
  };
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write");
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("fsync");
  if (::close(fd) != 0) {
    ::unlink(temporary.c_str());
    throw_errno("close " + temporary.string());
  }
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    ::unlink(temporary.c_str());
    errno = saved;
    throw_errno("rename " + temporary.string());
  }
  fsync_directory(path.parent_path());
}

int remove_stale_files(const fs::path& jobs_dir, const std::vector<std::string>& known_ids) {
  int removed = 0;
  std::error_code ec;
  if (!fs::is_directory(jobs_dir, ec)) return 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(jobs_dir, ec)) {
    const std::string id = entry.path().filename().string();
    if (std::find(known_ids.begin(), known_ids.end(), id) == known_ids.end()) {
      fs::remove_all(entry.path(), ec);
      ++removed;
      continue;
    }
    for (const fs::directory_entry& file : fs::directory_iterator(entry.path(), ec)) {
      const std::string name = file.path().filename().string();
      if (name.starts_with(".") && name.find(".tmp.") != std::string::npos) {
        fs::remove(file.path(), ec);
        ++removed;
      }
    }
  }
  return removed;
}

json result_document(const std::string& id, const json& summary) {
  const std::string base = "/v1/jobs/" + id;
  json document = summary;
  document["job"] = id;
  document["links"] = {{"job", base}, {"hdf5", base + "/result.h5"}};
  if (!document.contains("speeds") || !document["speeds"].is_array()) return document;
  json& speeds = document["speeds"];
  for (std::size_t k = 0; k < speeds.size(); ++k) add_speed_links(speeds[k], id, k);
  return document;
}

void add_speed_links(json& speed, const std::string& id, std::size_t k) {
  const std::string base = "/v1/jobs/" + id + "/speeds/" + std::to_string(k);
  speed["index"] = k;
  json links = json::object();
  for (const core::SeriesInfo& info : core::kSeries) {
    links[std::string(info.link)] = base + "/" + std::string(info.path_segment);
  }
  speed["links"] = std::move(links);
}

std::optional<ResultView> parse_result_view(std::string_view text) {
  for (const ResultView v : {ResultView::full, ResultView::bifurcation, ResultView::summary}) {
    if (to_string(v) == text) return v;
  }
  return std::nullopt;
}

std::string_view to_string(ResultView view) {
  switch (view) {
    case ResultView::full:
      return "full";
    case ResultView::bifurcation:
      return "bifurcation";
    case ResultView::summary:
      return "summary";
  }
  return "full";
}

void apply_view(json& speed, ResultView view) {
  if (!speed.is_object()) return;
  switch (view) {
    case ResultView::full:
      return;
    case ResultView::bifurcation: {
      const auto observed = speed.find("observed_element");
      const auto poincare = speed.find("poincare");
      if (poincare == speed.end() || !poincare->is_object()) return;
      json kept = json::object();
      if (observed != speed.end() && observed->is_string() &&
          poincare->contains(observed->get<std::string>())) {
        kept[observed->get<std::string>()] = (*poincare)[observed->get<std::string>()];
      }
      *poincare = std::move(kept);
      return;
    }
    case ResultView::summary:
      speed.erase("poincare");
      return;
  }
}

std::string result_file_name(ResultView view) {
  switch (view) {
    case ResultView::full:
      return std::string(kSummaryFileName);
    case ResultView::bifurcation:
    case ResultView::summary:
      return "summary-" + std::string(to_string(view)) + ".json";
  }
  return std::string(kSummaryFileName);
}

void write_result_documents(const fs::path& directory, const json& document) {
  for (const ResultView view : {ResultView::bifurcation, ResultView::summary, ResultView::full}) {
    json d = document;
    if (d.contains("speeds") && d["speeds"].is_array()) {
      for (json& speed : d["speeds"]) apply_view(speed, view);
    }
    const std::string text = json_text(d);
    // The .gz first: a summary.json on disk means every file of the result is there.
    write_file_durably(directory / (result_file_name(view) + std::string(kGzipSuffix)),
                       gzip_compress(text));
    write_file_durably(directory / result_file_name(view), text);
  }
}

std::optional<SeriesKind> parse_series_kind(std::string_view segment) {
  for (const core::SeriesInfo& info : core::kSeries) {
    if (info.path_segment == segment) return info.kind;
  }
  return std::nullopt;
}

std::string_view to_string(SeriesKind kind) { return core::series_info(kind).path_segment; }

std::string series_segments() {
  std::string out;
  for (const core::SeriesInfo& info : core::kSeries) {
    if (!out.empty()) out += ", ";
    out += info.path_segment;
  }
  return out;
}

SliceResult read_series_slice(const fs::path& file, const SliceRequest& request) {
  SliceResult result;
  const std::lock_guard lock(api::hdf5_mutex());
  try {
    const H5::H5File h5(file.string(), H5F_ACC_RDONLY);
    const H5::Group runs = h5.openGroup("runs");
    const hsize_t num_runs = runs.getNumObjs();
    const std::string run_name = std::to_string(request.speed_index);
    if (request.speed_index >= num_runs || !runs.nameExists(run_name)) {
      result.not_found = "speed index " + run_name + " does not exist: the job has " +
                         std::to_string(num_runs) + " speeds (0 to " +
                         std::to_string(num_runs == 0 ? 0 : num_runs - 1) + ")";
      return result;
    }
    const H5::Group run = runs.openGroup(run_name);
    std::vector<SeriesGroup> series;
    if (run.nameExists(group_name(request.kind))) {
      const H5::Group parent = run.openGroup(group_name(request.kind));
      const hsize_t n = parent.getNumObjs();
      for (hsize_t i = 0; i < n; ++i) {
        if (parent.getObjTypeByIdx(i) != H5G_GROUP) continue;
        const std::string link = parent.getObjnameByIdx(i);
        SeriesGroup s{unescape_h5_name(link), parent.openGroup(link), 0};
        if (request.name && s.name != *request.name) continue;
        if (!s.group.nameExists("t")) continue;  // rub statistics only, no series
        s.total = dataset_length(s.group.openDataSet("t"));
        series.push_back(std::move(s));
      }
    }
    if (request.name && series.empty()) {
      result.not_found = "no " + std::string(to_string(request.kind)) + " series named \"" +
                         *request.name + "\" at speed index " + run_name +
                         " (the job's outputs decide which series are stored)";
      return result;
    }
    // The cap is on the samples of the whole response, shared by the series.
    const std::uint64_t per_series =
        std::max<std::uint64_t>(1, request.max_points / std::max<std::size_t>(1, series.size()));
    const std::uint64_t rows_asked = std::min(request.count.value_or(per_series), per_series);
    json out_series = json::object();
    for (const SeriesGroup& s : series) {
      const std::uint64_t available = available_rows(s.total, request.start, request.stride);
      const std::uint64_t rows = std::min(rows_asked, available);
      json entry = {{"total", s.total}, {"count", rows}};
      entry["next_start"] =
          rows < available ? json(request.start + rows * request.stride) : json(nullptr);
      entry["columns"] = read_series(s, request.start, rows, request.stride);
      out_series[s.name] = std::move(entry);
    }
    json body = {{"speed_index", request.speed_index},
                 {"kind", std::string(to_string(request.kind))},
                 {"start", request.start},
                 {"stride", request.stride},
                 {"count", rows_asked},
                 {"max_points", request.max_points},
                 {"capped", request.count.has_value() && *request.count > per_series}};
    const std::optional<double> speed_rpm = read_double_attribute(run, "speed_rpm");
    body["speed_rpm"] = speed_rpm ? json(*speed_rpm) : json(nullptr);
    body["series"] = std::move(out_series);
    result.body = std::move(body);
  } catch (const H5::Exception& e) {
    throw std::runtime_error("reading " + file.string() + ": " + e.getDetailMsg() + " (" +
                             e.getFuncName() + ")");
  }
  return result;
}

std::string file_etag(const fs::path& file, std::uint64_t& size) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) throw_errno("stat " + file.string());
  size = static_cast<std::uint64_t>(st.st_size);
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "\"%llx-%llx-%llx\"",
                static_cast<unsigned long long>(st.st_size),
                static_cast<unsigned long long>(st.st_mtim.tv_sec) * 1000000000ull +
                    static_cast<unsigned long long>(st.st_mtim.tv_nsec),
                static_cast<unsigned long long>(st.st_ino));
  return buffer;
}

std::variant<NoRange, ByteRange, RangeUnsatisfiable> parse_range(std::string_view header,
                                                                 std::uint64_t size) {
  constexpr std::string_view kUnit = "bytes=";
  if (!header.starts_with(kUnit)) return NoRange{};
  std::string_view spec = header.substr(kUnit.size());
  while (!spec.empty() && spec.front() == ' ') spec.remove_prefix(1);
  while (!spec.empty() && spec.back() == ' ') spec.remove_suffix(1);
  if (spec.find(',') != std::string_view::npos) return NoRange{};  // several ranges: whole file
  const auto dash = spec.find('-');
  if (dash == std::string_view::npos) return NoRange{};
  const auto parse = [](std::string_view text, std::uint64_t& out) {
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
    return !text.empty() && ec == std::errc() && ptr == text.data() + text.size();
  };
  const std::string_view first_text = spec.substr(0, dash);
  const std::string_view last_text = spec.substr(dash + 1);
  if (first_text.empty()) {  // suffix: the last N bytes
    std::uint64_t suffix = 0;
    if (!parse(last_text, suffix)) return NoRange{};
    if (suffix == 0 || size == 0) return RangeUnsatisfiable{};
    return ByteRange{size - std::min(suffix, size), size - 1};
  }
  std::uint64_t first = 0;
  if (!parse(first_text, first)) return NoRange{};
  std::uint64_t last = size == 0 ? 0 : size - 1;
  if (!last_text.empty()) {
    if (!parse(last_text, last)) return NoRange{};
    if (last < first) return NoRange{};  // invalid: ignored (RFC 9110 §14.1.1)
  }
  if (first >= size) return RangeUnsatisfiable{};
  return ByteRange{first, std::min(last, size - 1)};
}

DataDirectoryProbe::DataDirectoryProbe(fs::path jobs_dir) : jobs_dir_(std::move(jobs_dir)) {}

bool DataDirectoryProbe::writable(std::string& reason) {
  const std::lock_guard lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (!checked_ ||
      std::chrono::duration<double>(now - *checked_).count() >= kProbeIntervalSeconds) {
    reason_.clear();
    writable_ = probe(reason_);
    checked_ = now;
  }
  reason = reason_;
  return writable_;
}

void DataDirectoryProbe::note_failure() {
  const std::lock_guard lock(mutex_);
  checked_.reset();
}

bool DataDirectoryProbe::probe(std::string& reason) const {
  struct statvfs fs_info {};
  if (::statvfs(jobs_dir_.c_str(), &fs_info) != 0) {
    reason = std::string("the data directory cannot be examined: ") + std::strerror(errno);
    return false;
  }
  if ((fs_info.f_flag & ST_RDONLY) != 0) {
    reason = "the data directory is on a read-only file system";
    return false;
  }
  const auto free_bytes = static_cast<std::uint64_t>(fs_info.f_bavail) * fs_info.f_frsize;
  if (free_bytes < kMinFreeBytes) {
    reason = "the data directory has " + std::to_string(free_bytes) + " bytes free, less than " +
             std::to_string(kMinFreeBytes) + " (results cannot be written)";
    return false;
  }
  const fs::path file = jobs_dir_ / ".probe";
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) {
    reason = std::string("the data directory is not writable: ") + std::strerror(errno);
    return false;
  }
  const char byte = 'x';
  const bool ok = ::write(fd, &byte, 1) == 1 && ::fsync(fd) == 0;
  const int saved = errno;
  ::close(fd);
  ::unlink(file.c_str());
  if (!ok) {
    reason = std::string("the data directory is not writable: ") + std::strerror(saved);
    return false;
  }
  return true;
}

std::string check_result_file(const fs::path& file, std::int64_t expected_bytes) {
  const std::string name = file.filename().string();
  std::error_code ec;
  const auto size = fs::file_size(file, ec);
  if (ec) return name + " is missing (" + ec.message() + ")";
  if (name == kResultFileName) {
    static constexpr char kSignature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
    if (expected_bytes > 0 && size != static_cast<std::uintmax_t>(expected_bytes)) {
      return name + " has " + std::to_string(size) + " bytes, the job wrote " +
             std::to_string(expected_bytes) + " (truncated or replaced)";
    }
    char head[sizeof kSignature] = {};
    std::ifstream in(file, std::ios::binary);
    if (!in.read(head, sizeof head) || std::memcmp(head, kSignature, sizeof head) != 0) {
      return name + " does not start with the HDF5 signature (damaged)";
    }
    return {};
  }
  std::ifstream in(file, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) return name + " cannot be read";
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!doc.is_object()) return name + " is not a JSON object (damaged)";
  return {};
}

std::string redact_paths(std::string text, const fs::path& data_dir) {
  std::vector<std::string> prefixes;
  std::error_code ec;
  const fs::path absolute = fs::absolute(data_dir, ec);
  if (!ec) prefixes.push_back(absolute.lexically_normal().string());
  const fs::path canonical = fs::weakly_canonical(data_dir, ec);
  if (!ec) prefixes.push_back(canonical.string());
  // Longest first: a prefix of another is replaced after it.
  std::sort(prefixes.begin(), prefixes.end(),
            [](const std::string& a, const std::string& b) { return a.size() > b.size(); });
  for (std::string prefix : prefixes) {
    while (prefix.size() > 1 && prefix.back() == '/') prefix.pop_back();
    if (prefix.empty() || prefix == "." || prefix == "/") continue;
    for (auto at = text.find(prefix); at != std::string::npos; at = text.find(prefix, at + 4)) {
      text.replace(at, prefix.size(), "DATA");
    }
  }
  return text;
}

}  // namespace rotordem::server
