#include "core/analysis/spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/analysis/signals.h"

namespace rotordem::core::analysis {
namespace {

using testing::kGolden;
using testing::kTwoPi;

// Log-parabolic interpolation on a >= 2x zero-padded Hann spectrum: the amplitude bias of an
// isolated line is < 1.6e-3 over all sub-bin offsets (measured; worst at padding exactly 2).
constexpr double kAmplitudeTolerance = 3e-3;
// ... and the frequency bias < 1.6e-3 of the native resolution 1/(N dt) (measured).
constexpr double kFrequencyTolerance = 3e-3;
// A line far from all others (>= 20 bins) has no leakage: the fraction of f_run is this exact.
constexpr double kFractionTolerance = 1e-4;

struct Line {
  double frequency;  // [Hz]
  double amplitude;
  double phase;  // [rad]
};

std::vector<double> sum_of_lines(const std::vector<Line>& lines, double dt, int num) {
  std::vector<double> x(static_cast<std::size_t>(num), 0.3);  // with a DC offset to remove
  for (int j = 0; j < num; ++j) {
    for (const Line& l : lines)
      x[j] += l.amplitude * std::cos(kTwoPi * l.frequency * j * dt + l.phase);
  }
  return x;
}

TEST(Spectrum, RecoversAmplitudesAndFrequenciesOfASumOfSines) {
  const double dt = 1e-3;  // [s]
  const int num = 3000;    // not a power of two: zero-padded to 8192
  const std::vector<Line> lines{{50.3, 1.0, 0.2}, {123.7, 0.25, 1.0}, {211.1, 0.05, -0.5}};
  const Spectrum s = amplitude_spectrum(sum_of_lines(lines, dt, num), dt);
  ASSERT_EQ(s.status, Status::ok) << s.reason;
  EXPECT_EQ(s.fft_length, 8192);
  EXPECT_NEAR(s.resolution, 1.0 / (num * dt), 1e-12);

  const std::vector<SpectralPeak> peaks = find_peaks(s);
  ASSERT_EQ(peaks.size(), lines.size());            // no sidelobe, no DC line
  for (std::size_t i = 0; i < lines.size(); ++i) {  // strongest first = the order above
    EXPECT_NEAR(peaks[i].frequency, lines[i].frequency, kFrequencyTolerance * s.resolution) << i;
    EXPECT_NEAR(peaks[i].amplitude / lines[i].amplitude, 1.0, kAmplitudeTolerance) << i;
  }
}

TEST(Spectrum, ExpressesLinesAsFractionsOfTheRunningFrequency) {
  const double f_run = 50.0;             // [Hz]
  const double dt = 1.0 / (16 * f_run);  // 16 samples per revolution
  const int num = 16 * 1024;             // 1024 revolutions
  const std::vector<Line> lines{{f_run, 1.0, 0.0},
                                {f_run / 2.0, 0.4, 0.3},
                                {f_run / 5.0, 0.2, 0.7},
                                {kGolden * f_run, 0.1, 1.1}};
  const SpectrumSummary sum = summarise_spectrum(sum_of_lines(lines, dt, num), dt, f_run);
  ASSERT_EQ(sum.status, Status::ok) << sum.reason;
  ASSERT_EQ(sum.peaks.size(), 4u);
  EXPECT_EQ(sum.peaks[0].label, "1X");
  EXPECT_EQ(sum.peaks[1].label, "1/2X");
  EXPECT_EQ(sum.peaks[2].label, "1/5X");
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(sum.peaks[i].on_fraction) << i;
  // The golden line: its fraction is found, and it is *not* a simple fraction at this resolution.
  EXPECT_NEAR(sum.peaks[3].fraction, kGolden, kFractionTolerance);
  EXPECT_EQ(sum.peaks[3].label, "8/13X");
  EXPECT_FALSE(sum.peaks[3].on_fraction);
  EXPECT_NEAR(sum.fraction_resolution, 1.0 / 1024.0, 1e-12);
  // Pure lines: the floor between them is window leakage, far below any chaotic floor.
  EXPECT_LT(sum.floor_db, -150.0);
}

TEST(Spectrum, RectangularWindowIsExactOnTheBins) {
  const double dt = 1.0 / 64.0;
  const int num = 64;  // lines at integer Hz fall on the native bins
  SpectrumOptions opt;
  opt.hann_window = false;
  opt.padding_factor = 1;
  const Spectrum s =
      amplitude_spectrum(sum_of_lines({{4.0, 0.7, 0.4}, {9.0, 0.2, 0.0}}, dt, num), dt, opt);
  ASSERT_EQ(s.status, Status::ok);
  EXPECT_NEAR(s.amplitude[4], 0.7, 1e-12);
  EXPECT_NEAR(s.amplitude[9], 0.2, 1e-12);
  EXPECT_NEAR(s.amplitude[5], 0.0, 1e-12);
}

TEST(Spectrum, BadInputReturnsAReason) {
  const std::vector<double> few(8, 1.0);
  const Spectrum a = amplitude_spectrum(few, 1e-3);
  EXPECT_EQ(a.status, Status::insufficient_data);
  EXPECT_FALSE(a.reason.empty());
  std::vector<double> nan(64, 0.0);
  nan[10] = std::nan("");
  EXPECT_EQ(amplitude_spectrum(nan, 1e-3).status, Status::non_finite);
  EXPECT_EQ(amplitude_spectrum(std::vector<double>(64, 0.0), 0.0).status, Status::invalid_argument);
  EXPECT_TRUE(find_peaks(a).empty());
}

}  // namespace
}  // namespace rotordem::core::analysis
