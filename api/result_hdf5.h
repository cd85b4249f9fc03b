// core::RunResult -> HDF5 (the HDF5 C++ API). The layout is documented in api/HDF5_LAYOUT.md.
//
//   /                      attributes format, format_version, rotordem_version, created
//   /scene                 the scene document (scene_to_json), a JSON string
//   /runs/<k>/             one run: attributes speed_rpm, dt, status, ...; groups orbit/,
//                          poincare/, contacts/, bearings/, extremes/, final_state/
//
// A sweep file is the same with one /runs/<k> per speed (k in run order) plus a /sweep group
// (written by the sweep, not here). Every dataset has a string attribute `units`.
//
// Files are only ever created through write_file_atomically(): written under a temporary name
// in the same directory, flushed, fsync'ed and renamed, so the final name never holds a
// partial file. The HDF5 C++ API is not thread-safe: every use of it in the process must hold
// hdf5_mutex() (write_file_atomically() takes it).
#pragma once

#include <H5Cpp.h>

#include <cstddef>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string_view>

#include "core/run/run.h"
#include "core/model/scene.h"

namespace rotordem::api {

inline constexpr std::string_view kResultFormat = "rotordem-results";
inline constexpr int kResultFormatVersion = 2;  // 2: UDUNITS units, dimension scales

std::mutex& hdf5_mutex();

// Creates `path` atomically: writes the file-level attributes, calls `fill`, then flushes,
// fsyncs and renames the temporary file to `path` (replacing an existing file). If anything
// throws, the temporary file is removed, an existing `path` is left as it was, and the
// exception propagates (an H5::Exception as std::runtime_error, with HDF5's message).
// Holds hdf5_mutex() throughout.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(H5::H5File&)>& fill);

// The dataset /scene: scene_to_json(scene) as a JSON string.
void write_scene(H5::Group& root, const core::Scene& scene);

// Creates /runs/<k> (and /runs when missing) under `root`.
H5::Group create_run_group(H5::Group& root, std::size_t k);

// Writes one run into `run` (an empty group): reusable for each speed of a sweep.
void write_run(H5::Group& run, const core::RunResult& result);

// A single-run file: the scene and the run as /runs/0.
void write_run_file(const std::filesystem::path& path, const core::Scene& scene,
                    const core::RunResult& result);

}  // namespace rotordem::api
