// Amplitude spectrum of a real, uniformly sampled signal, with peak picking and a broadband floor.
//
// Method (docs/physics.md §5.2(c)). The window-weighted mean is removed, the N samples are
// multiplied by the periodic Hann window w_j = (1 - cos(2 pi j / N)) / 2, zero-padded to
// L = the next power of two >= padding_factor N, and transformed by the radix-2 FFT (fft.h).
// Zero padding, not Bluestein:
// it only interpolates the spectrum between the N native bins (the resolution stays
// 1 / (N dt)), and a finer grid makes the peak interpolation below more accurate. The
// single-sided amplitude is corrected for the window's coherent gain,
//
//   A(f_k) = 2 |X_k| / sum_j w_j,   f_k = k / (L dt),   k = 0 ... L/2   (no factor 2 at 0, L/2),
//
// so a line a cos(2 pi f t + phi) reads A = a at its peak. Peaks are local maxima over the
// window's main-lobe half-width (2 native bins for Hann, so sidelobes are never peaks; nor is
// anything within it of DC, where no line can be resolved from the mean), refined
// by a parabola through the log-amplitudes of the three bins around the maximum (Smith & Serra,
// ICMC 1987):  delta = (alpha - gamma) / (2 (alpha - 2 beta + gamma)),
// f = (k + delta) / (L dt), ln A = beta - (alpha - gamma) delta / 4.
// Each peak is expressed as a fraction f / f_run of a running frequency with its nearest simple
// fraction p/q (q <= 16, fraction.h), e.g. 1X, 1/2X, 1/5X.
//
// Broadband floor: the median amplitude over the bins above DC and up to kFloorBandHarmonics
// times the running frequency (the whole range when it is not given). Lines occupy a vanishing
// fraction of the bins, so the median is the level between them: at round-off or window
// leakage for periodic and quasi-periodic signals, tens of dB higher for chaos.
//
// Symbols: N samples, dt sample interval [s] (or the caller's unit), L FFT length, f [1/unit],
// f_run the running (rotation) frequency in the same unit.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/analysis/common.h"
#include "core/analysis/fraction.h"

namespace rotordem::core::analysis {

// Main-lobe half-width of the periodic Hann window, in native bins (its first zero).
inline constexpr double kHannMainLobeBins = 2.0;
// ... and of the rectangular window.
inline constexpr double kRectMainLobeBins = 1.0;
// Upper end of the floor band, in multiples of the running frequency: rotor motion lives below
// a few X; above it a smooth orbit's spectrum falls to round-off whatever the regime.
inline constexpr double kFloorBandHarmonics = 4.0;
// Below this many samples no line can be resolved from its neighbours.
inline constexpr int kSpectrumMinSamples = 16;

struct SpectrumOptions {
  bool hann_window = true;  // false: rectangular (exact for lines on the bins only)
  bool remove_mean = true;  // the DC line would hide low-frequency components
  int padding_factor = 2;   // L >= padding_factor * N
};

struct Spectrum {
  Status status = Status::insufficient_data;
  std::string reason;
  std::vector<double> frequency;  // f_k [1/unit], k = 0 ... L/2
  std::vector<double> amplitude;  // A(f_k), signal units
  int num_samples = 0;            // N
  int fft_length = 0;             // L
  double resolution = 0.0;        // 1 / (N dt): separation of resolvable lines [1/unit]
  double main_lobe_bins = 0.0;    // kHannMainLobeBins or kRectMainLobeBins
};

Spectrum amplitude_spectrum(std::span<const double> signal, double sample_interval,
                            const SpectrumOptions& options = {});

struct PeakOptions {
  int max_peaks = 8;                     // strongest peaks kept, sorted by amplitude
  double min_relative_amplitude = 1e-3;  // of the largest peak (-60 dB)
  double min_floor_ratio = 10.0;         // peak / broadband floor (20 dB above it)
  double running_frequency = 0.0;        // f_run [1/unit]; 0 = no fractions
  int max_denominator = 16;              // q of the nearest fraction
};

struct SpectralPeak {
  double frequency = 0.0;    // [1/unit], interpolated
  double amplitude = 0.0;    // signal units, interpolated
  double fraction = 0.0;     // f / f_run (0 when no running frequency)
  Fraction nearest;          // nearest p/q of `fraction`
  std::string label;         // e.g. "1/2X"
  bool on_fraction = false;  // |fraction - p/q| <= resolution / f_run
};

std::vector<SpectralPeak> find_peaks(const Spectrum& spectrum, const PeakOptions& options = {});

// Median amplitude over the bins 1 <= k with f_k <= max_frequency (0 = no upper limit); 0 when
// the band holds no bin.
double broadband_floor(const Spectrum& spectrum, double max_frequency = 0.0);

// Everything the classifier needs from a signal, without the spectrum arrays.
struct SpectrumSummary {
  Status status = Status::insufficient_data;
  std::string reason;
  std::vector<SpectralPeak> peaks;   // strongest first
  double floor = 0.0;                // broadband floor, signal units
  double floor_db = 0.0;             // 20 log10(floor / strongest peak) [dB], <= 0
  double resolution = 0.0;           // [1/unit]
  double fraction_resolution = 0.0;  // resolution / f_run
};

SpectrumSummary summarise_spectrum(std::span<const double> signal, double sample_interval,
                                   double running_frequency, const SpectrumOptions& options = {},
                                   const PeakOptions& peak_options = {});

}  // namespace rotordem::core::analysis
