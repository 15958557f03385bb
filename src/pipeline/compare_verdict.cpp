// SPDX-License-Identifier: Apache-2.0
// The recommendation of `irnuc compare` (see compare_verdict.hpp).
#include "irnuc/pipeline/compare_verdict.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include <nlohmann/json.hpp>

#include "irnuc/metrics.hpp"

namespace irnuc {
namespace {

// One method's summary, as the verdict reads it.
struct Judged {
  const CompareRow* row;
  double sharp, leak;
  bool corrects, keeps;
  bool burns;  ///< burns the still scene in (VerdictRules::max_map_scene, max_scene_loss)
  /// Roughness and column noise over the raw's, summed: what is left of the pattern (both
  /// also hold the scene, the same for every method that keeps it).
  double residual;
};

std::string dn(double v) { return fmt::format("{:.4g} DN", v); }

// The method of `rows` whose value `key` is smallest (non-finite values skipped), or "".
std::string argmin(const std::vector<Judged>& rows, const std::function<double(const Judged&)>& key,
                   const std::function<bool(const Judged&)>& allowed) {
  std::string best;
  double best_v = 0;
  for (const auto& j : rows) {
    const double v = key(j);
    if (!allowed(j) || !std::isfinite(v)) continue;
    if (best.empty() || v < best_v) {
      best = j.row->method;
      best_v = v;
    }
  }
  return best;
}

}  // namespace

Verdict compare_verdict(const CompareResult& r, const VerdictRules& rules) {
  Verdict v;
  if (r.rows.size() < 2) return v;
  const FrameMetrics& raw = r.rows.front().summary;
  const bool stripes = raw.colnoise >= rules.few_stripes_dn;
  std::vector<Judged> js;
  for (std::size_t i = 1; i < r.rows.size(); ++i) {
    const CompareRow& row = r.rows[i];
    Judged j{&row,
             sharpness_ratio(row.summary.sharpness, raw.sharpness),
             sharpness_ratio(row.summary.scene_leak, raw.sharpness),
             false,
             false,
             false,
             row.summary.roughness / raw.roughness +
                 (stripes ? row.summary.colnoise / raw.colnoise : 0.0)};
    // Column noise also holds the scene's own column structure: either measure falling far
    // enough shows the pattern was removed.
    j.corrects = (stripes && row.summary.colnoise <= rules.max_colnoise_share * raw.colnoise) ||
                 row.summary.roughness <= rules.min_roughness_drop * raw.roughness;
    // Without a second frame there is no leak or sharpness to read: nothing rules it out.
    // NaN (a flat mean, one frame) rules nothing out, as above.
    j.burns =
        row.still.map_scene > rules.max_map_scene && row.still.scene_loss > rules.max_scene_loss;
    j.keeps = (!std::isfinite(j.leak) || j.leak <= rules.max_leak) &&
              (!std::isfinite(j.sharp) || std::abs(j.sharp - 1) <= rules.sharp_tolerance) &&
              !j.burns;
    js.push_back(j);
  }
  const auto any = [](const Judged&) { return true; };
  const auto keeps = [](const Judged& j) { return j.keeps; };
  const auto corrects = [](const Judged& j) { return j.corrects; };
  const auto col = [](const Judged& j) { return j.row->summary.colnoise; };
  const auto rough = [](const Judged& j) { return j.row->summary.roughness; };
  const auto leak = [](const Judged& j) { return j.leak; };
  auto put = [&](const char* column, const std::string& m) {
    if (!m.empty()) v.winners[column] = m;
  };
  // Each metric's column: a truth-free measure that rewards a lower value (pattern) is won only
  // by methods that keep the scene (burn-in and blur lower it too); one read against the raw
  // only by methods that correct (not correcting leaks nothing).
  for (const MetricSpec& s : metric_table()) {
    if (!*s.compare) continue;
    const auto key = [&s, &raw](const Judged& j) {
      const double x = compared_value(s, j.row->summary, raw);
      return s.better == MetricBetter::higher     ? -x
             : s.better == MetricBetter::near_raw ? std::abs(x - 1)
                                                  : x;
    };
    const bool pattern = s.needs == MetricNeeds::none && s.better == MetricBetter::lower;
    put(s.compare,
        argmin(js, key,
               pattern                       ? std::function<bool(const Judged&)>(keeps)
               : s.needs == MetricNeeds::raw ? std::function<bool(const Judged&)>(corrects)
                                             : std::function<bool(const Judged&)>(any)));
  }
  put("converge", argmin(
                      js,
                      [](const Judged& j) -> double {
                        const auto& c = j.row->converged;
                        return c && *c >= 0 ? static_cast<double>(*c)
                                            : std::numeric_limits<double>::quiet_NaN();
                      },
                      any));
  put("ghost", argmin(
                   js, [](const Judged& j) { return j.row->ghost_excess; }, any));
  put("mpix_per_s", argmin(
                        js, [](const Judged& j) { return -j.row->mpix_per_s; }, any));

  const std::string lowest_rough = argmin(js, rough, any), lowest_col = argmin(js, col, any);
  const Judged* chosen = nullptr;
  std::string tie;  // the method that leaves a little less pattern but leaks more
  if (r.with_truth) {
    v.method = v.winners.count("rmse") ? v.winners["rmse"] : "";
    for (const auto& j : js)
      if (j.row->method == v.method) chosen = &j;
    // No method nearer the truth than the raw: every one of them makes it worse (a camera
    // with no fixed pattern to remove, say), so none is named.
    if (chosen && !(chosen->row->summary.rmse < raw.rmse)) {
      v.reason = fmt::format(
          "the lowest RMSE against the truth, {} ({}), is not below the raw's ({}): no "
          "method brings the frames nearer the truth, the raw has no fixed pattern they "
          "remove; keep it uncorrected",
          dn(chosen->row->summary.rmse), chosen->row->method, dn(raw.rmse));
      v.method.clear();
      chosen = nullptr;
    }
    // The truth's RMSE sees burn-in too, but a frame mean weighs a faint still scene little:
    // one within 5 % of the lowest that keeps the still scene (and is below the raw's) is the
    // safer.
    if (chosen && chosen->burns) {
      const double best = chosen->row->summary.rmse;
      const std::string safer = argmin(
          js, [](const Judged& j) { return j.row->summary.rmse; },
          [&](const Judged& j) {
            return !j.burns && j.row->summary.rmse <= 1.05 * best && j.row->summary.rmse < raw.rmse;
          });
      if (!safer.empty()) {
        v.method = safer;
        for (const auto& j : js)
          if (j.row->method == safer) chosen = &j;
      }
    }
    if (chosen)
      v.reason = fmt::format("its RMSE against the truth is {} ({}, raw {}){}",
                             v.method == v.winners["rmse"]
                                 ? "the lowest"
                                 : "within 5 % of the lowest and it keeps the still scene",
                             dn(chosen->row->summary.rmse), dn(raw.rmse),
                             std::isfinite(chosen->row->ghost_excess)
                                 ? fmt::format("; ghost excess {}", dn(chosen->row->ghost_excess))
                                 : std::string());
  } else {
    const auto residual = [](const Judged& j) { return j.residual; };
    std::string m = argmin(js, residual, [](const Judged& j) { return j.corrects && j.keeps; });
    if (!m.empty()) {
      // A residual within 5 % of the lowest is a tie: the one that leaks less is the safer.
      double best = 0;
      for (const auto& j : js)
        if (j.row->method == m) best = j.residual;
      const std::string calmer = argmin(js, leak, [&](const Judged& j) {
        return j.corrects && j.keeps && j.residual <= 1.05 * best;
      });
      if (!calmer.empty() && calmer != m) {
        tie = m;
        m = calmer;
      }
      v.method = m;
      for (const auto& j : js)
        if (j.row->method == m) chosen = &j;
      v.reason = fmt::format(
          "it leaves {} pattern (roughness {:.4g}, raw {:.4g}; column noise {}, raw {}) "
          "of the methods that correct and keep the scene (scene leak <= {:g}, sharpness "
          "within 1 +- {:g}, correction map not shaped like the still scene){}",
          tie.empty() ? "the least" : "nearly the least", chosen->row->summary.roughness,
          raw.roughness, dn(chosen->row->summary.colnoise), dn(raw.colnoise), rules.max_leak,
          rules.sharp_tolerance,
          tie.empty() ? std::string()
                      : fmt::format("; {} leaves about as little but leaks more", tie));
    } else if (!(m = argmin(js, leak, [&](const Judged& j) {
                   // A method whose frames lost detail or gained flicker too lowers roughness
                   // by changing the scene (a camera with no pattern to remove, say): not named.
                   return j.corrects && !j.burns &&
                          (!std::isfinite(j.sharp) ||
                           std::abs(j.sharp - 1) <= rules.sharp_tolerance);
                 })).empty()) {
      v.method = m;
      for (const auto& j : js)
        if (j.row->method == m) chosen = &j;
      v.reason = fmt::format(
          "no method both corrects and keeps the scene; it leaks least ({:.3f}) of those that "
          "correct: check its correction map for a burned-in scene (still detail kept {:.2f})",
          chosen->leak, chosen->row->still.kept);
    } else if (std::any_of(js.begin(), js.end(),
                           [](const Judged& j) { return j.corrects && !j.burns; })) {
      v.reason = fmt::format(
          "every method that lowers the roughness or column noise does it by changing the "
          "scene (scene leak above {:g} and sharpness further than {:g} from 1, or a correction "
          "map shaped like the still scene): the raw may have too little fixed pattern to "
          "correct",
          rules.max_leak, rules.sharp_tolerance);
    } else if (std::any_of(js.begin(), js.end(), corrects)) {
      // Naming the least bad of them would recommend a method that wipes still objects out.
      v.reason =
          "every method that removes the pattern also burns the still scene in (its correction "
          "map is shaped like the scene): the raw may have too little fixed pattern to correct";
    } else {
      v.reason =
          "no method removed the fixed pattern (roughness at most 80 % of the raw's, or column "
          "noise at most half of it)";
    }
  }
  for (const auto& j : js) {
    if (chosen && j.row == chosen->row) continue;
    const FrameMetrics& s = j.row->summary;
    std::string why;
    if (r.with_truth) {
      why = fmt::format("RMSE {}", dn(s.rmse));
      if (!j.keeps && std::isfinite(j.leak))
        why += fmt::format(", scene leak {:.3f}, sharpness {:.3f}", j.leak, j.sharp);
      if (j.burns)
        why += fmt::format(
            ", its correction map is shaped like the still scene (correlation "
            "{:.2f}, {:.0f} % of the scene's detail taken away)",
            j.row->still.map_scene, 100 * j.row->still.scene_loss);
    } else if (!j.corrects) {
      why = fmt::format(
          "roughness {:.4g} and column noise {} are hardly below the raw's: it "
          "hardly corrects (its low scene leak means nothing)",
          s.roughness, dn(s.colnoise));
    } else if (j.burns) {
      why = fmt::format(
          "its correction map is shaped like the still scene (correlation {:.2f} > {:g}) and "
          "takes {:.0f} % of the scene's detail away (> {:g} %; still detail kept {:.2f}): it "
          "burns the still scene in",
          j.row->still.map_scene, rules.max_map_scene, 100 * j.row->still.scene_loss,
          100 * rules.max_scene_loss, j.row->still.kept);
    } else if (std::isfinite(j.leak) && j.leak > rules.max_leak) {
      why = fmt::format("scene leak {:.3f} > {:g}: its estimate follows the scene (burn-in)",
                        j.leak, rules.max_leak);
    } else if (!j.keeps) {
      why = j.sharp < 1 ? fmt::format("sharpness {:.3f}: the scene lost detail (blur)", j.sharp)
                        : fmt::format("sharpness {:.3f}: it adds flicker of its own", j.sharp);
    } else if (j.row->method == tie) {
      why = fmt::format(
          "leaves about as little pattern (roughness {:.4g}, column noise {}) but "
          "leaks more ({:.3f} against {:.3f})",
          s.roughness, dn(s.colnoise), j.leak, chosen->leak);
    } else {
      why = fmt::format("leaves more pattern (roughness {:.4g}, column noise {})", s.roughness,
                        dn(s.colnoise));
    }
    if (j.corrects && !j.keeps && (j.row->method == lowest_rough || j.row->method == lowest_col))
      why += j.row->method == lowest_col ? ", although its column noise is the lowest"
                                         : ", although its roughness is the lowest";
    v.others.emplace_back(j.row->method, why);
  }
  return v;
}

std::string verdict_json(const Verdict& v, const VerdictRules& rules) {
  nlohmann::json j;
  j["method"] = v.method.empty() ? nlohmann::json(nullptr) : nlohmann::json(v.method);
  j["reason"] = v.reason;
  j["others"] = nlohmann::json::array();
  for (const auto& [m, why] : v.others) j["others"].push_back({{"method", m}, {"why", why}});
  j["winners"] = v.winners;
  j["rules"] = {{"max_leak", rules.max_leak},
                {"sharp_tolerance", rules.sharp_tolerance},
                {"max_colnoise_share", rules.max_colnoise_share},
                {"min_roughness_drop", rules.min_roughness_drop},
                {"few_stripes_dn", rules.few_stripes_dn},
                {"max_map_scene", rules.max_map_scene},
                {"max_scene_loss", rules.max_scene_loss}};
  return j.dump(2) + "\n";
}

}  // namespace irnuc
