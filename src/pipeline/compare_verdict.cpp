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

// The metrics the verdict reads, found in the table by their MetricRole.
struct Roles {
  const MetricSpec& error = metric_of_role(MetricRole::truth_error);
  const MetricSpec& texture = metric_of_role(MetricRole::texture);
  const MetricSpec& stripes = metric_of_role(MetricRole::stripes);
  const MetricSpec& detail = metric_of_role(MetricRole::detail);
  const MetricSpec& leak = metric_of_role(MetricRole::leak);
};

// One method's summary, as the verdict reads it.
struct Judged {
  const CompareRow* row;
  double sharp, leak;  ///< the detail and leak roles over the raw's detail
  bool corrects, keeps;
  bool burns;  ///< burns the still scene in (VerdictRules::max_map_scene, max_scene_loss)
  /// The texture and stripes roles over the raw's, summed: what is left of the pattern (both
  /// also hold the scene, the same for every method that keeps it).
  double residual;
  double error, texture, stripes;  ///< the row's summary of those roles
};

// A value with 4 significant digits and the metric's unit.
std::string with_unit(const MetricSpec& s, double v) {
  return *s.unit ? fmt::format("{:.4g} {}", v, s.unit) : fmt::format("{:.4g}", v);
}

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
  const Roles ro;
  const FrameMetrics& raw_summary = r.rows.front().summary;
  const auto value = [](const FrameMetrics& m, const MetricSpec& s) { return metric_value(m, s); };
  const double raw_error = value(raw_summary, ro.error),
               raw_texture = value(raw_summary, ro.texture),
               raw_stripes = value(raw_summary, ro.stripes),
               raw_detail = value(raw_summary, ro.detail);
  const bool stripes = raw_stripes >= rules.few_stripes_dn;
  std::vector<Judged> js;
  for (std::size_t i = 1; i < r.rows.size(); ++i) {
    const CompareRow& row = r.rows[i];
    const FrameMetrics& m = row.summary;
    Judged j{
        &row,
        ratio_to_raw(value(m, ro.detail), raw_detail),
        ratio_to_raw(value(m, ro.leak), raw_detail),
        false,
        false,
        false,
        value(m, ro.texture) / raw_texture + (stripes ? value(m, ro.stripes) / raw_stripes : 0.0),
        value(m, ro.error),
        value(m, ro.texture),
        value(m, ro.stripes)};
    // The stripes metric also holds the scene's own column structure: either measure falling
    // far enough shows the pattern was removed.
    j.corrects = (stripes && j.stripes <= rules.max_colnoise_share * raw_stripes) ||
                 j.texture <= rules.min_roughness_drop * raw_texture;
    // Without a second frame there is no leak or detail to read: nothing rules it out.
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
  const auto col = [](const Judged& j) { return j.stripes; };
  const auto rough = [](const Judged& j) { return j.texture; };
  const auto leak = [](const Judged& j) { return j.leak; };
  auto put = [&](const char* column, const std::string& m) {
    if (!m.empty()) v.winners[column] = m;
  };
  // Each metric's column: a truth-free measure that rewards a lower value (pattern) is won only
  // by methods that keep the scene (burn-in and blur lower it too); one read against the raw
  // only by methods that correct (not correcting leaks nothing).
  for (const MetricSpec& s : metric_table()) {
    if (!*s.compare) continue;
    const auto key = [&s, &raw_summary](const Judged& j) {
      const double x = compared_value(s, j.row->summary, raw_summary);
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
    const std::string error_col = ro.error.compare;
    v.method = v.winners.count(error_col) ? v.winners[error_col] : "";
    for (const auto& j : js)
      if (j.row->method == v.method) chosen = &j;
    // No method nearer the truth than the raw: every one of them makes it worse (a camera
    // with no fixed pattern to remove, say), so none is named.
    if (chosen && !(chosen->error < raw_error)) {
      v.reason = fmt::format(
          "the lowest {} against the truth, {} ({}), is not below the raw's ({}): no "
          "method brings the frames nearer the truth, the raw has no fixed pattern they "
          "remove; keep it uncorrected",
          ro.error.term, with_unit(ro.error, chosen->error), chosen->row->method,
          with_unit(ro.error, raw_error));
      v.method.clear();
      chosen = nullptr;
    }
    // The truth's error sees burn-in too, but a frame mean weighs a faint still scene little:
    // one within 5 % of the lowest that keeps the still scene (and is below the raw's) is the
    // safer.
    if (chosen && chosen->burns) {
      const double best = chosen->error;
      const std::string safer = argmin(
          js, [](const Judged& j) { return j.error; },
          [&](const Judged& j) {
            return !j.burns && j.error <= 1.05 * best && j.error < raw_error;
          });
      if (!safer.empty()) {
        v.method = safer;
        for (const auto& j : js)
          if (j.row->method == safer) chosen = &j;
      }
    }
    if (chosen)
      v.reason =
          fmt::format("its {} against the truth is {} ({}, raw {}){}", ro.error.term,
                      v.method == v.winners[error_col]
                          ? "the lowest"
                          : "within 5 % of the lowest and it keeps the still scene",
                      with_unit(ro.error, chosen->error), with_unit(ro.error, raw_error),
                      std::isfinite(chosen->row->ghost_excess)
                          ? fmt::format("; ghost excess {:.4g} DN", chosen->row->ghost_excess)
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
          "it leaves {} pattern ({} {}, raw {}; {} {}, raw {}) "
          "of the methods that correct and keep the scene ({} <= {:g}, {} "
          "within 1 +- {:g}, correction map not shaped like the still scene){}",
          tie.empty() ? "the least" : "nearly the least", ro.texture.term,
          with_unit(ro.texture, chosen->texture), with_unit(ro.texture, raw_texture),
          ro.stripes.term, with_unit(ro.stripes, chosen->stripes),
          with_unit(ro.stripes, raw_stripes), ro.leak.term, rules.max_leak, ro.detail.term,
          rules.sharp_tolerance,
          tie.empty() ? std::string()
                      : fmt::format("; {} leaves about as little but leaks more", tie));
    } else if (!(m = argmin(js, leak, [&](const Judged& j) {
                   // A method whose frames lost detail or gained flicker too lowers the texture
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
          "every method that lowers the {} or {} does it by changing the "
          "scene ({} above {:g} and {} further than {:g} from 1, or a correction "
          "map shaped like the still scene): the raw may have too little fixed pattern to "
          "correct",
          ro.texture.term, ro.stripes.term, ro.leak.term, rules.max_leak, ro.detail.term,
          rules.sharp_tolerance);
    } else if (std::any_of(js.begin(), js.end(), corrects)) {
      // Naming the least bad of them would recommend a method that wipes still objects out.
      v.reason =
          "every method that removes the pattern also burns the still scene in (its correction "
          "map is shaped like the scene): the raw may have too little fixed pattern to correct";
    } else {
      v.reason = fmt::format(
          "no method removed the fixed pattern ({} at most 80 % of the raw's, or {} at most half "
          "of it)",
          ro.texture.term, ro.stripes.term);
    }
  }
  for (const auto& j : js) {
    if (chosen && j.row == chosen->row) continue;
    std::string why;
    if (r.with_truth) {
      why = fmt::format("{} {}", ro.error.term, with_unit(ro.error, j.error));
      if (!j.keeps && std::isfinite(j.leak))
        why += fmt::format(", {} {:.3f}, {} {:.3f}", ro.leak.term, j.leak, ro.detail.term, j.sharp);
      if (j.burns)
        why += fmt::format(
            ", its correction map is shaped like the still scene (correlation "
            "{:.2f}, {:.0f} % of the scene's detail taken away)",
            j.row->still.map_scene, 100 * j.row->still.scene_loss);
    } else if (!j.corrects) {
      why = fmt::format(
          "{} {} and {} {} are hardly below the raw's: it "
          "hardly corrects (its low {} means nothing)",
          ro.texture.term, with_unit(ro.texture, j.texture), ro.stripes.term,
          with_unit(ro.stripes, j.stripes), ro.leak.term);
    } else if (j.burns) {
      why = fmt::format(
          "its correction map is shaped like the still scene (correlation {:.2f} > {:g}) and "
          "takes {:.0f} % of the scene's detail away (> {:g} %; still detail kept {:.2f}): it "
          "burns the still scene in",
          j.row->still.map_scene, rules.max_map_scene, 100 * j.row->still.scene_loss,
          100 * rules.max_scene_loss, j.row->still.kept);
    } else if (std::isfinite(j.leak) && j.leak > rules.max_leak) {
      why = fmt::format("{} {:.3f} > {:g}: its estimate follows the scene (burn-in)", ro.leak.term,
                        j.leak, rules.max_leak);
    } else if (!j.keeps) {
      why = j.sharp < 1
                ? fmt::format("{} {:.3f}: the scene lost detail (blur)", ro.detail.term, j.sharp)
                : fmt::format("{} {:.3f}: it adds flicker of its own", ro.detail.term, j.sharp);
    } else if (j.row->method == tie) {
      why = fmt::format(
          "leaves about as little pattern ({} {}, {} {}) but "
          "leaks more ({:.3f} against {:.3f})",
          ro.texture.term, with_unit(ro.texture, j.texture), ro.stripes.term,
          with_unit(ro.stripes, j.stripes), j.leak, chosen->leak);
    } else {
      why = fmt::format("leaves more pattern ({} {}, {} {})", ro.texture.term,
                        with_unit(ro.texture, j.texture), ro.stripes.term,
                        with_unit(ro.stripes, j.stripes));
    }
    if (j.corrects && !j.keeps && (j.row->method == lowest_rough || j.row->method == lowest_col))
      why += fmt::format(", although its {} is the lowest",
                         j.row->method == lowest_col ? ro.stripes.term : ro.texture.term);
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
