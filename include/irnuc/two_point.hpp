// SPDX-License-Identifier: Apache-2.0
// Two-point (blackbody) calibration: per-pixel gain and offset from a cold and a hot uniform
// sequence, the paper's "true data" reference, and the `two-point` method that applies them.
#pragma once

#include "irnuc/corrector.hpp"

namespace irnuc {

/// Per-pixel linear correction: corrected = gain·Y + offset.
struct Calibration {
  Frame<float> gain;
  Frame<float> offset;
};

/// Accumulates the temporal mean of a uniform (blackbody) sequence, frame by frame, in double.
class TemporalMean {
 public:
  TemporalMean(int width, int height);
  /// Adds one frame; throws InvalidArgument on a shape mismatch. O(W·H), no allocation.
  void add(AnyConstView frame);
  long long count() const noexcept { return n_; }
  /// The mean so far (throws InvalidArgument when no frame was added).
  Frame<double> mean() const;

 private:
  int w_, h_;
  long long n_ = 0;
  std::vector<double> sum_;
};

/// The physical bounds of a calibration (those the state loader puts on a correction): a gain is
/// 0 (a pixel that does not respond) or in (0, kMaxCalibrationGain]; an offset is within
/// ±kMaxCalibrationOffset DN (2^36).
inline constexpr double kMaxCalibrationGain = 1000;
inline constexpr double kMaxCalibrationOffset = 68719476736.0;

/// Refuses a calibration with a coefficient outside those bounds (NaN and infinities included):
/// DataError naming `source` (the file, or empty) and the first such pixel.
void check_calibration(const Calibration& cal, const std::string& source);

/// Calibration mapping each pixel's cold mean c and hot mean h to the spatial means C and H of
/// the two sequences: gain = (H − C)/(h − c), offset = C − gain·c. Pixels that do not respond
/// (h − c ≤ (H − C)/kMaxCalibrationGain, dead or stuck) get gain 0 and offset (C + H)/2: a
/// flat, finite value.
/// Throws InvalidArgument when shapes differ or the hot mean is not above the cold mean.
Calibration two_point_calibration(const Frame<double>& cold_mean, const Frame<double>& hot_mean);

// The `two-point` method applies a Calibration: make_corrector("two-point", w, h, {}, ctx) with
// ctx.calibration set.

}  // namespace irnuc
