// SPDX-License-Identifier: Apache-2.0
// Which method `irnuc compare` recommends and why, and the best value of each table column,
// following docs/metrics.md: a smoother picture is only better if the scene was kept.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "irnuc/pipeline/compare_job.hpp"

namespace irnuc {

/// The rules of the verdict (docs/metrics.md, "Choosing a method"). The verdict reads the
/// metrics by their MetricRole (metric_of_role()) and names them by their MetricSpec::term.
struct VerdictRules {
  /// The leak role over the raw's detail above this: the correction follows the scene (burn-in
  /// or blur).
  double max_leak = 0.05;
  /// The detail role over the raw's further than this from 1: detail lost (below) or flicker
  /// added (above).
  double sharp_tolerance = 0.05;
  /// A method corrects when its stripes metric is at most this share of the raw's, or its
  /// texture metric at most `min_roughness_drop` of the raw's (the stripes also hold the
  /// scene's own column structure, the texture the scene's: either falling far enough shows it).
  double max_colnoise_share = 0.5;
  double min_roughness_drop = 0.8;
  /// The raw's stripes metric below this (DN): the sequence has almost no stripes, that metric
  /// is not read.
  double few_stripes_dn = 0.1;
  /// A method burns the still scene in when its mean correction map is shaped like the scene
  /// (StaticScene::map_scene above max_map_scene) and takes a real share of it away
  /// (StaticScene::scene_loss above max_scene_loss). The detail and leak roles cannot see this:
  /// they read frame-to-frame changes, in which a still scene, like the fixed pattern, cancels.
  double max_map_scene = 0.5;
  double max_scene_loss = 0.25;
};

struct Verdict {
  std::string method;  ///< the method to use ("" when none qualifies)
  std::string reason;  ///< one sentence: why
  /// Per method that was not chosen: why not (e.g. "<leak term> 0.110 > 0.05: ...").
  std::vector<std::pair<std::string, std::string>> others;
  /// Column → the method with its best value: each metric with a MetricSpec::compare column
  /// (by its compared_value() and MetricBetter), then converge, ghost and mpix_per_s. A
  /// truth-free metric where lower is better is won only by methods that keep the scene (it
  /// rewards burn-in), one read against the raw only by methods that correct (not correcting
  /// leaks nothing).
  std::map<std::string, std::string> winners;
};

/// The verdict on a comparison; with a truth the lowest truth error decides (one within 5 % of
/// it that does not burn the still scene in is preferred to one that does), without one the
/// least residual pattern (the texture plus the stripes metric, each over the raw's) among the
/// methods that correct and keep the scene, moving and still. Generic over the rows: any method the
/// registry holds is judged by the same measures.
Verdict compare_verdict(const CompareResult& r, const VerdictRules& rules = {});

/// The verdict as JSON text (method, reason, others, winners, rules), for the report page.
std::string verdict_json(const Verdict& v, const VerdictRules& rules = {});

}  // namespace irnuc
