// A job's files under DATA/jobs/<id>/ and how the server reads them.
//
//   result.h5     the whole job (api::write_sweep_hdf5: /runs/<k>/... per speed, /sweep)
//   summary.json  GET /v1/jobs/{id}/result: api::sweep_summary_json plus links to the series
//   summary-bifurcation.json, summary-summary.json  the other views (ResultView); *.gz: gzip
//
// Series slices are hyperslab reads of /runs/<k>/<group>/<name>/<column> for every series of
// the registry (core/run/series.h: the URL segment, the HDF5 group, the result links):
// only the selected samples are read, never a whole dataset. The HDF5 C++ API is not
// thread-safe, so every read holds api::hdf5_mutex() (as the writers do).
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "core/run/series.h"
#include "core/study/job.h"

namespace rotordem::server {

inline constexpr std::string_view kResultFileName = "result.h5";
inline constexpr std::string_view kSummaryFileName = "summary.json";
inline constexpr std::string_view kGzipSuffix = ".gz";

std::filesystem::path job_directory(const std::filesystem::path& jobs_dir, const std::string& id);

// Writes `bytes` to `path` under a temporary name in the same directory, fsyncs it, renames it
// and fsyncs the directory: `path` holds the old file or the whole new one, never a part.
void write_file_durably(const std::filesystem::path& path, std::string_view bytes);

// Start-up clean-up of DATA/jobs: removes temporary files left by a crash mid-write and the
// directories of jobs the store no longer has (a delete interrupted between the two steps).
// Returns the number of entries removed.
int remove_stale_files(const std::filesystem::path& jobs_dir,
                       const std::vector<std::string>& known_ids);

// The document served by GET /v1/jobs/{id}/result: api::sweep_summary_json with the job's id,
// and in each speed its index and the links to its series.
nlohmann::json result_document(const std::string& id, const nlohmann::json& summary);

// Views of a result (?view= on GET .../result and .../speeds): each speed's entry
//   full         as api::sweep_summary_json writes it (the Poincare points of every element)
//   bifurcation  the Poincare points of the observed element only (what a bifurcation diagram
//                plots: a few times smaller than full)
//   summary      no Poincare points (regime, period, evidence, run summary: a few KB a speed)
enum class ResultView { full, bifurcation, summary };
std::optional<ResultView> parse_result_view(std::string_view text);
std::string_view to_string(ResultView view);
// A speed's entry of the full result in `view`.
void apply_view(nlohmann::json& speed, ResultView view);
// The file of a finished job's result document in `view` (summary.json is the full one).
std::string result_file_name(ResultView view);

// Writes the result document in every view (result_file_name) and each one's gzip-encoded form
// (+ kGzipSuffix, served as it is to a client that accepts gzip) into `directory`, durably.
void write_result_documents(const std::filesystem::path& directory, const nlohmann::json& document);

// The `index` and `links` (to the series) of speed k of job `id`, as in result_document.
void add_speed_links(nlohmann::json& speed, const std::string& id, std::size_t k);

using core::SeriesKind;
std::optional<SeriesKind> parse_series_kind(std::string_view path_segment);
std::string_view to_string(SeriesKind kind);  // the path segment
std::string series_segments();                // "orbit, poincare, ...": every path segment

struct SliceRequest {
  SeriesKind kind = SeriesKind::orbit;
  std::uint64_t speed_index = 0;
  std::optional<std::string> name;     // one element (or contact "inner:outer"); none = all
  std::uint64_t start = 0;             // first sample
  std::optional<std::uint64_t> count;  // samples per series; none = as many as the cap allows
  std::uint64_t stride = 1;
  std::uint64_t max_points = 0;  // cap on the samples of the whole response (all series)
};

struct SliceResult {
  std::optional<nlohmann::json> body;
  std::string not_found;  // set when the speed, the name or the series does not exist
};

// Reads a slice of `file` (a job's result.h5). Throws std::runtime_error on an HDF5 failure.
SliceResult read_series_slice(const std::filesystem::path& file, const SliceRequest& request);

// A strong entity tag for an immutable file (size, modification time, inode).
std::string file_etag(const std::filesystem::path& file, std::uint64_t& size);

// The Range header of a GET against a file of `size` bytes (RFC 9110 §14): a single byte range
// is honoured; several ranges or an unparsable header are ignored (whole file, 200).
struct ByteRange {
  std::uint64_t first = 0;
  std::uint64_t last = 0;  // inclusive
};
struct RangeUnsatisfiable {};
struct NoRange {};
std::variant<NoRange, ByteRange, RangeUnsatisfiable> parse_range(std::string_view header,
                                                                 std::uint64_t size);

// Whether the data directory can take a job's files: not read-only, at least kMinFreeBytes
// free, and a small file can be created, written, fsynced and removed (DATA/jobs/.probe). The
// answer is kept for kProbeInterval, so that GET /readyz stays cheap; after a failed write
// (note_failure) the next check probes again at once.
class DataDirectoryProbe {
 public:
  static constexpr std::uint64_t kMinFreeBytes = std::uint64_t{16} << 20;
  static constexpr double kProbeIntervalSeconds = 2.0;

  explicit DataDirectoryProbe(std::filesystem::path jobs_dir);
  // True when writable; else false and `reason` (no absolute path in it).
  bool writable(std::string& reason);
  void note_failure();

 private:
  bool probe(std::string& reason) const;

  const std::filesystem::path jobs_dir_;
  std::mutex mutex_;
  std::optional<std::chrono::steady_clock::time_point> checked_;
  bool writable_ = false;
  std::string reason_;
};

// Checks a finished job's result file before it is served: an HDF5 file of the size the job
// recorded (`expected_bytes`, when > 0) starting with the HDF5 signature; a summary that is a
// JSON object. Empty when it is sound, else why not (no absolute path in it).
std::string check_result_file(const std::filesystem::path& file, std::int64_t expected_bytes);

// `text` with every occurrence of the data directory's absolute path (and of `data_dir` as
// given) replaced by "DATA": error messages that reach clients never name server paths.
std::string redact_paths(std::string text, const std::filesystem::path& data_dir);

}  // namespace rotordem::server
