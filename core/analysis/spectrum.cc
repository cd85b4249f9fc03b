#include "core/analysis/spectrum.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <numeric>

#include "core/analysis/fft.h"

namespace rotordem::core::analysis {

Spectrum amplitude_spectrum(std::span<const double> signal, double sample_interval,
                            const SpectrumOptions& options) {
  Spectrum s;
  const std::size_t num = signal.size();
  s.num_samples = static_cast<int>(num);
  if (!(sample_interval > 0.0) || !std::isfinite(sample_interval) || options.padding_factor < 1) {
    return fail(s, Status::invalid_argument,
                "need a finite sample interval > 0 and padding_factor >= 1");
  }
  if (!all_finite(signal)) {
    return fail(s, Status::non_finite, "the signal contains NaN or Inf");
  }
  if (num < static_cast<std::size_t>(kSpectrumMinSamples)) {
    return fail(s, Status::insufficient_data,
                std::to_string(num) + " samples; a spectrum needs at least " +
                    std::to_string(kSpectrumMinSamples));
  }

  const std::size_t len = next_power_of_two(num * static_cast<std::size_t>(options.padding_factor));
  std::vector<double> window(num, 1.0);
  if (options.hann_window) {
    for (std::size_t j = 0; j < num; ++j) {
      window[j] = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * static_cast<double>(j) /
                                        static_cast<double>(num)));
    }
  }
  const double window_sum = std::accumulate(window.begin(), window.end(), 0.0);
  // The window-weighted mean: removing it zeroes the windowed signal's DC bin exactly.
  double mean = 0.0;
  if (options.remove_mean) {
    for (std::size_t j = 0; j < num; ++j) mean += window[j] * signal[j];
    mean /= window_sum;
  }
  std::vector<std::complex<double>> data(len, 0.0);
  for (std::size_t j = 0; j < num; ++j) data[j] = window[j] * (signal[j] - mean);
  fft(data);  // len is a power of two by construction

  const std::size_t num_bins = len / 2 + 1;
  s.frequency.resize(num_bins);
  s.amplitude.resize(num_bins);
  const double bin = 1.0 / (static_cast<double>(len) * sample_interval);
  for (std::size_t k = 0; k < num_bins; ++k) {
    const double one_sided = (k == 0 || k == len / 2) ? 1.0 : 2.0;
    s.frequency[k] = static_cast<double>(k) * bin;
    s.amplitude[k] = one_sided * std::abs(data[k]) / window_sum;
  }
  s.fft_length = static_cast<int>(len);
  s.resolution = 1.0 / (static_cast<double>(num) * sample_interval);
  s.main_lobe_bins = options.hann_window ? kHannMainLobeBins : kRectMainLobeBins;
  s.status = Status::ok;
  return s;
}

double broadband_floor(const Spectrum& spectrum, double max_frequency) {
  std::vector<double> band;
  band.reserve(spectrum.amplitude.size());
  for (std::size_t k = 1; k < spectrum.amplitude.size(); ++k) {
    if (max_frequency > 0.0 && spectrum.frequency[k] > max_frequency) break;
    band.push_back(spectrum.amplitude[k]);
  }
  return band.empty() ? 0.0 : quantile(std::move(band), 0.5);
}

std::vector<SpectralPeak> find_peaks(const Spectrum& spectrum, const PeakOptions& options) {
  std::vector<SpectralPeak> peaks;
  const std::vector<double>& a = spectrum.amplitude;
  const auto num_bins = static_cast<std::ptrdiff_t>(a.size());
  if (spectrum.status != Status::ok || num_bins < 3 || options.max_peaks < 1) return peaks;

  // Guard half-width in padded bins: one main lobe.
  const auto guard = static_cast<std::ptrdiff_t>(std::ceil(
      spectrum.main_lobe_bins * spectrum.fft_length / static_cast<double>(spectrum.num_samples)));
  const double largest = *std::max_element(a.begin() + 1, a.end());
  const double floor = broadband_floor(spectrum, kFloorBandHarmonics * options.running_frequency);
  const double threshold =
      std::max(options.min_relative_amplitude * largest, options.min_floor_ratio * floor);
  if (!(largest > 0.0)) return peaks;

  const double bin = spectrum.frequency[1];
  for (std::ptrdiff_t k = guard + 1; k + 1 < num_bins; ++k) {  // DC's main lobe holds no line
    if (!(a[k] > 0.0) || a[k] < threshold) continue;
    bool is_max = true;
    for (std::ptrdiff_t i = std::max<std::ptrdiff_t>(0, k - guard);
         i <= std::min(num_bins - 1, k + guard) && is_max; ++i) {
      is_max = i < k ? a[i] < a[k] : (i == k || a[i] <= a[k]);
    }
    if (!is_max) continue;
    SpectralPeak p;
    p.frequency = static_cast<double>(k) * bin;
    p.amplitude = a[k];
    if (a[k - 1] > 0.0 && a[k + 1] > 0.0) {
      const double alpha = std::log(a[k - 1]), beta = std::log(a[k]), gamma = std::log(a[k + 1]);
      const double curvature = alpha - 2.0 * beta + gamma;
      if (curvature < 0.0) {
        const double delta = 0.5 * (alpha - gamma) / curvature;
        p.frequency = (static_cast<double>(k) + delta) * bin;
        p.amplitude = std::exp(beta - 0.25 * (alpha - gamma) * delta);
      }
    }
    peaks.push_back(p);
  }
  std::sort(peaks.begin(), peaks.end(),
            [](const SpectralPeak& x, const SpectralPeak& y) { return x.amplitude > y.amplitude; });
  if (peaks.size() > static_cast<std::size_t>(options.max_peaks)) {
    peaks.resize(static_cast<std::size_t>(options.max_peaks));
  }
  if (options.running_frequency > 0.0) {
    for (SpectralPeak& p : peaks) {
      p.fraction = p.frequency / options.running_frequency;
      p.nearest = nearest_fraction(p.fraction, options.max_denominator);
      p.label = harmonic_label(p.nearest);
      p.on_fraction = std::abs(p.nearest.error) <= spectrum.resolution / options.running_frequency;
    }
  }
  return peaks;
}

SpectrumSummary summarise_spectrum(std::span<const double> signal, double sample_interval,
                                   double running_frequency, const SpectrumOptions& options,
                                   const PeakOptions& peak_options) {
  SpectrumSummary out;
  const Spectrum s = amplitude_spectrum(signal, sample_interval, options);
  out.status = s.status;
  out.reason = s.reason;
  if (s.status != Status::ok) return out;
  PeakOptions po = peak_options;
  po.running_frequency = running_frequency;
  out.peaks = find_peaks(s, po);
  out.floor = broadband_floor(s, kFloorBandHarmonics * running_frequency);
  out.resolution = s.resolution;
  out.fraction_resolution = running_frequency > 0.0 ? s.resolution / running_frequency : 0.0;
  const double top = out.peaks.empty() ? 0.0 : out.peaks.front().amplitude;
  // Clamp an exactly-zero floor to -400 dB so the number stays finite.
  out.floor_db = top > 0.0 ? 20.0 * std::log10(std::max(out.floor, 1e-20 * top) / top) : 0.0;
  return out;
}

}  // namespace rotordem::core::analysis
