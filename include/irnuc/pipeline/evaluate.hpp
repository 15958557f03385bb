// SPDX-License-Identifier: Apache-2.0
// Per-frame quality metrics of a sequence against an optional truth, shared by `evaluate`,
// `demo` and `compare`.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "irnuc/frame.hpp"
#include "irnuc/frame_range.hpp"
#include "irnuc/io.hpp"
#include "irnuc/metrics.hpp"

namespace irnuc {

/// The default PSNR peak for data of this type and observed maximum: 255 for u8, 65535 for
/// u16, and for f32 the smallest 2^b − 1 (b = 8, 10, 12, 14, 16) at or above the maximum.
double default_peak(PixelType t, double max_value);

/// default_peak of the reference frame `ref` (frame `frame` of `path`), from the largest of its
/// finite values (NaN and infinite pixels are skipped). Throws DataError naming the file and
/// frame when it holds no finite value (an all-NaN truth has no peak to score against).
double reference_peak(PixelType t, const Frame<float>& ref, const std::string& path,
                      std::int64_t frame);

/// Mean over rows [i0, i1) of each metric (NaN columns stay NaN). i0 < i1 ≤ rows.size().
FrameMetrics mean_metrics(const std::vector<FrameMetrics>& rows, std::size_t i0, std::size_t i1);

/// The CSV columns of MetricsTable::write_csv: frame, then every metric of metric_table() that
/// needs no raw; with the raw input, raw_NAME of each truth-free metric, NAME_ratio (corrected
/// over raw, per frame) of each MetricBetter::near_raw one, then the metrics that need the raw.
std::vector<std::string> evaluate_columns(bool with_raw);

/// Accumulates per-frame metrics and writes the CSV (evaluate_columns()).
struct MetricsTable {
  std::vector<FrameMetrics> rows;
  std::int64_t first_frame = 0;  ///< input frame number of rows[0] (the CSV's frame column)
  /// Mean over frames [i0, i1) of each column (NaN columns stay NaN).
  FrameMetrics mean(std::size_t i0, std::size_t i1) const { return mean_metrics(rows, i0, i1); }
  /// The first frame's row and the mean of the last 10% of frames (at least one frame).
  FrameMetrics first() const { return rows.front(); }
  FrameMetrics last_tenth() const;
  /// With `raw` (the raw input's table, same length) the CSV adds the raw's columns
  /// (evaluate_columns(true)).
  void write_csv(const std::string& path, const MetricsTable* raw = nullptr) const;
};

/// Evaluates `test` (and `truth`, when not empty) frame by frame, both read with `hints`, over
/// `frames` of each. With `raw` not empty, the raw input is evaluated in lockstep (same range)
/// into `*raw_table` (required then), for the raw-beside-corrected comparison. Throws DataError
/// when shapes or frame counts differ, naming the file and frame, or when the range selects no
/// frame.
MetricsTable evaluate_sequences(const std::string& truth, const std::string& test,
                                const RawHints& hints, std::optional<double> peak,
                                FrameRange frames = {}, const std::string& raw = "",
                                MetricsTable* raw_table = nullptr);

}  // namespace irnuc
