// A synthetic RunResult with every series and statistic filled, for the writer tests (C++ and
// h5py). Sizes exceed the HDF5 writer's compression threshold so that chunking is exercised.
#pragma once

#include <cstddef>

#include "core/run/run.h"
#include "core/model/scene.h"

namespace rotordem::api::testing {

inline constexpr std::size_t kSeriesSamples = 5000;  // orbit, contact and bearing series
inline constexpr std::size_t kPoincareSamples = 64;
inline constexpr double kSpeedRpm = 3000.0;
inline constexpr double kDt = 2.0e-5;              // [s]
inline constexpr double kOrbitAmplitude = 1.0e-4;  // [m]

// status: completed, or diverged with a filled Divergence.
core::RunResult synthetic_result(core::RunStatus status = core::RunStatus::completed);
// The scene the synthetic result pretends to come from (elements named as in the series).
core::Scene synthetic_scene();

}  // namespace rotordem::api::testing
