// SPDX-License-Identifier: Apache-2.0
// The method registry (the list of every method's entry) and the shared part of every corrector.
#include <cmath>

#include "badpix/bad_pixels.hpp"
#include "framework/corrector_base.hpp"
#include "framework/input_guard.hpp"
#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"
#include "irnuc/nearest_name.hpp"
#include "methods/methods_internal.hpp"

namespace irnuc {

Corrector::~Corrector() = default;

namespace detail {

CorrectorBase::CorrectorBase(int width, int height) : width_(width), height_(height) {
  if (width < 1 || height < 1)
    throw InvalidArgument("frame shape " + std::to_string(width) + "x" + std::to_string(height) +
                          " is empty");
}

CorrectorBase::~CorrectorBase() = default;

void CorrectorBase::make_stage() {
  LearntPlanes lp;
  learnt_planes(lp);
  bad_ = std::make_unique<BadPixelStage>(width_, height_, lp);
}

void CorrectorBase::process(AnyConstView in, FrameView<float> out) {
  if (in.width != width_ || in.height != height_)
    throw InvalidArgument(name() + ": frame is " + std::to_string(in.width) + "x" +
                              std::to_string(in.height) + ", the corrector was built for " +
                              std::to_string(width_) + "x" + std::to_string(height_),
                          {"", frames_});
  if (out.width != width_ || out.height != height_)
    throw InvalidArgument(name() + ": output frame shape differs from the input's", {"", frames_});
  if (!in.data || !out.data) throw InvalidArgument(name() + ": null frame data", {"", frames_});
  if (in.type == PixelType::f32) detail::check_input_magnitude(in.as<float>(), name(), frames_);
  // The fast path: no map and finite samples (always so for u8/u16) go straight to the method.
  if ((bad_ && bad_->mapped() > 0) ||
      (in.type == PixelType::f32 && any_nonfinite(in.as<float>()))) {
    if (!bad_) make_stage();
    last_bad_ = bad_->run(*this, in, out);
  } else {
    last_bad_ = 0;
    step(in, out);
  }
  ++frames_;
}

void CorrectorBase::set_bad_pixels(ConstView<std::uint8_t> map) {
  if (map.empty() && !bad_) return;
  if (!map.empty() && (map.width != width_ || map.height != height_))
    throw InvalidArgument(name() + ": bad-pixel map is " + std::to_string(map.width) + "x" +
                          std::to_string(map.height) + ", frames are " + std::to_string(width_) +
                          "x" + std::to_string(height_));
  if (!map.empty()) {
    long long bad = 0;
    for (int y = 0; y < map.height; ++y)
      for (int x = 0; x < map.width; ++x) bad += map(x, y) != 0;
    // Every sample would be replaced from no valid neighbour: the output would be all zero.
    if (bad == static_cast<long long>(map.width) * map.height)
      throw InvalidArgument(name() +
                            ": the bad-pixel map marks every pixel bad (nonzero = bad), so no "
                            "valid sample is left to correct from; is the map inverted?");
  }
  if (!bad_) make_stage();
  bad_->set_map(map);
}

long long CorrectorBase::static_bad_pixels() const noexcept { return bad_ ? bad_->mapped() : 0; }

}  // namespace detail

const std::vector<MethodInfo>& methods() {
  // Display order: the default, the paper's filter and its other variants, calibration, then
  // the rivals.
#define IRNUC_METHOD_ENTRY(id) detail::id##_method(),
  static const std::vector<MethodInfo> all = {IRNUC_METHODS(IRNUC_METHOD_ENTRY)};
#undef IRNUC_METHOD_ENTRY
  return all;
}

const std::string& default_method_name() { return methods().front().name; }

const MethodInfo& method(const std::string& name) {
  std::string known;
  std::vector<std::string> names;
  for (const auto& m : methods()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
    names.push_back(m.name);
  }
  const std::string best = nearest_name(name, names);
  throw InvalidArgument("unknown method '" + name + "'" +
                        (best.empty() ? "" : "; did you mean " + best + "?") + " (known: " + known +
                        ")");
}

namespace {
void check_probe_support(const MethodInfo& m, const MethodContext& ctx) {
  if (!m.probe && (ctx.probe_x >= 0 || ctx.probe_y >= 0))
    throw InvalidArgument(m.name +
                          ": has no probe diagnostics (a probe pixel is for the Kalman "
                          "methods)");
}
}  // namespace

std::unique_ptr<Corrector> make_corrector(const std::string& name, int width, int height,
                                          const ParamMap& params, const MethodContext& ctx) {
  const MethodInfo& m = method(name);
  check_probe_support(m, ctx);
  return m.make(width, height, params, ctx);
}

std::unique_ptr<Corrector> detail::make_corrector_any_window(const std::string& name, int width,
                                                             int height, const ParamMap& params,
                                                             const MethodContext& ctx) {
  using Make = std::unique_ptr<Corrector> (*)(int, int, const ParamMap&, const MethodContext&);
#define IRNUC_METHOD_MAKER(id) &detail::id##_any_window,
  static const Make makers[] = {IRNUC_METHODS(IRNUC_METHOD_MAKER)};
#undef IRNUC_METHOD_MAKER
  const MethodInfo& m = method(name);
  check_probe_support(m, ctx);
  return makers[&m - methods().data()](width, height, params, ctx);
}

std::vector<DiagnosticSpec> reported_diagnostics(const MethodInfo& m, bool with_probe) {
  std::vector<DiagnosticSpec> out;
  for (const auto& d : m.diagnostics)
    if (with_probe || !d.probe_only) out.push_back(d);
  return out;
}

DiagnosticNotes::DiagnosticNotes(const MethodInfo& m) : method_(m.name) {
  for (const auto& d : m.diagnostics)
    if (!d.rule.text.empty()) counts_.push_back({d});
}

void DiagnosticNotes::add(long long frame, const Diagnostics& d) noexcept {
  for (auto& c : counts_) {
    if (frame < c.spec.rule.first_frame || !d.has(c.spec.name)) continue;
    ++c.seen;
    // A NaN value is not below the threshold: an unknown value is not evidence.
    if (d.get(c.spec.name) < c.spec.rule.below) ++c.counted;
  }
}

std::vector<std::string> DiagnosticNotes::notes() const {
  std::vector<std::string> out;
  for (const auto& c : counts_) {
    if (c.seen == 0) continue;
    const double share = static_cast<double>(c.counted) / static_cast<double>(c.seen);
    if (share < c.spec.rule.share) continue;
    // Rounded down, so that "100 %" means every frame.
    const std::string pct =
        std::to_string(static_cast<int>(std::floor(share * 100.0 + 1e-9))) + " %";
    std::string text(c.spec.rule.text);
    if (auto k = text.find("{share}"); k != std::string::npos) text.replace(k, 7, pct);
    out.push_back(method_ + ": " + text);
  }
  return out;
}

}  // namespace irnuc
