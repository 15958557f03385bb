// SPDX-License-Identifier: Apache-2.0
// Internal: column and row offsets learnt without registration, from robust per-frame line
// profiles, applied only where the profile stands out of what the scene along a line explains.
#pragma once

#include <cstddef>
#include <vector>

#include <hwy/contrib/sort/vqsort.h>

namespace irnuc::detail {

/// One family of lines (the columns, or the rows) of a frame and what they have shown.
///
/// Each measured frame gives every line two profile values of the frame's high-pass (the frame
/// minus its box mean over the 2r+1 neighbouring lines: a line offset passes whole, a smooth
/// scene not): its median along the line, and its clipped mean (the samples clipped to the
/// median ± 2.5 robust standard deviations; on coarsely quantised video the median snaps to a
/// level and the mean does not), each with its standard error from the line's MAD.
///
/// In one view a line offset and the scene's structure along the line look alike, and a still
/// camera gives one view forever. So the error of a line's mean over frames is taken as the
/// larger of one frame's error (the scene's texture along the line, which may never change)
/// and the frames' spread over their number (what does change), and the estimate is:
/// - per line, the clipped mean shrunk by that error: `mean · max(0, 1 − 4·err²/mean²)`, times
///   1 within 6 robust std (over the lines) of the shrunk values, 0 beyond 9 (a line far out of
///   the others' spread is a scene line, not an offset of the same pattern);
/// - for the whole family, times an evidence weight: the lines' medians must spread beyond their
///   own errors by `threshold` (Z = 1.4826 · MAD over the lines of the mean median / √ of the
///   median squared error, robust so that a few scene lines far out do not pass); the weight
///   rises from 0 at Z = threshold to 1 at threshold + 2. A scene must hold the same structure
///   along most of every line, and on most lines, to pass.
/// Zero until `min_count` frames were measured.
struct LineProfile {
  int lines = 0;
  std::vector<float> sum, se2, sq;     // clipped means: sum, squared errors, squares (DN, DN²)
  std::vector<float> msum, mse2, msq;  // medians: the same
  double count = 0;                    // frames measured (forgetting keeps it below `memory`)
  std::vector<float> value;            // the estimate applied, DN, zero mean over the lines
  std::vector<float> work;             // scratch of estimate()
  double evidence = 0;                 // Z of the last estimate (standard errors)

  void resize(int n);
  void clear();
  /// Counts one frame's profile (one value per line of each array), forgetting geometrically
  /// past `memory` frames so that an offset that drifts is followed. Cost O(lines).
  void add(const float* mean, const float* mean_se, const float* med, const float* med_se,
           double memory);
  /// Recomputes `value` and `evidence`; returns the RMS of `value` (DN). Cost O(lines).
  double estimate(int min_count, double threshold);
};

/// The samples a line profile is measured on: per line of the columns (columns = true) or
/// rows of a w × h frame, y minus its box mean over 2r+1 lines (clipped at the border) at every
/// `step`-th position along the line, into out: line i's `line_samples_count()` values
/// contiguous from out + i·count. acc is scratch (w + 1 doubles reserved: none allocated).
/// Cost O(w·h / step) for the columns, O(w·h) for the rows.
void line_samples(const float* y, int w, int h, bool columns, int r, int step, float* out,
                  std::vector<double>& acc);
/// The samples per line of line_samples(): ceil(h / step) for the columns, ceil(w / step) for
/// the rows.
int line_samples_count(int w, int h, bool columns, int step);
/// Lines [i0, i1) of the samples (`count` per line): the median into med, the robust standard
/// deviation (1.4826 · MAD) into scale and the median's standard error (1.2533 · scale / √n,
/// at least 1e-3) into se, DN. tmp is scratch (count reserved: none allocated); sort is one
/// thread's sorter (Highway's vectorised quicksort: a line is sorted once, and the MAD is then
/// read by walking out from the median, the values nth_element would give at half the cost).
/// Cost O((i1 − i0)·count·log count).
void line_medians(const float* samples, int count, int i0, int i1, std::vector<float>& tmp,
                  const hwy::Sorter& sort, float* med, float* scale, float* se);
/// Lines [i0, i1): the mean of the samples clipped to med ± 2.5·s into cmean and its standard
/// error (1.2533 · s / √n, at least 1e-3) into cse, with s the line's scale but at least
/// `floor` (the lines' median scale: a line of a flat, quantised scene has a MAD of 0 and would
/// clip everything to its median). Cost O((i1 − i0)·count).
void line_clipped_means(const float* samples, int count, int i0, int i1, const float* med,
                        const float* scale, float floor, float* cmean, float* cse);

/// The floor line_clipped_means() takes: the median of the `lines` scales (DN), through tmp
/// (lines reserved: none allocated). Cost O(lines).
float line_scale_floor(const float* scale, int lines, std::vector<float>& tmp);

/// The whole profile, in one thread: line_samples, line_medians and line_clipped_means over
/// every line, with the lines' median scale as the floor. samples holds w·h floats; tmp
/// max(w, h) and acc w + 1 reserved allocate nothing. scale is the lines' robust standard
/// deviations (DN).
void measure_line_profile(const float* y, int w, int h, bool columns, int r, int step,
                          float* samples, std::vector<float>& tmp, std::vector<double>& acc,
                          float* med, float* se, float* scale, float* cmean, float* cse);

}  // namespace irnuc::detail
