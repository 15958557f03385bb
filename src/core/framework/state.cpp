// SPDX-License-Identifier: Apache-2.0
// Saving and restoring a corrector's state: the visitors over the method's state visit, the
// checks that make a load all-or-nothing, and restore_corrector().
#include "irnuc/state.hpp"

#include <cmath>
#include <limits>

#include "framework/corrector_base.hpp"
#include "irnuc/error.hpp"
#include "irnuc/number_text.hpp"
#include "irnuc/two_point.hpp"

namespace irnuc {

const StatePlane* SavedState::find(const std::string& name) const noexcept {
  for (const auto& p : planes)
    if (p.name == name) return &p;
  return nullptr;
}

namespace {

// Frame counts beyond 2^53 are not exact in a double and could overflow when counted on.
constexpr long long kMaxStateFrames = 1LL << 53;

// Copies the visited memory out into blocks.
class Exporter final : public StateVisitor {
 public:
  explicit Exporter(std::vector<StatePlane>& out) : out_(out) {}
  void f32(const char* name, float* data, std::size_t n, const Bounds&) override {
    StatePlane p;
    p.name = name;
    p.f32.assign(data, data + n);
    out_.push_back(std::move(p));
  }
  void f64(const char* name, double* data, std::size_t n, const Bounds&) override {
    StatePlane p;
    p.name = name;
    p.is_f64 = true;
    p.f64.assign(data, data + n);
    out_.push_back(std::move(p));
  }

 private:
  std::vector<StatePlane>& out_;
};

const ParamSpec* spec_of(const MethodInfo& info, const std::string& name) {
  for (const auto& p : info.params)
    if (p.name == name) return &p;
  return nullptr;
}

// How an Importer walks the blocks: `check` only compares names, types and sizes with the
// visit (the memory untouched); `load` checks every value against what the visit declares and
// copies it into the visited memory; `undo` copies back a state saved from the same corrector,
// unchecked.
enum class Pass { check, load, undo };

// The load pass checks each block when the visit reaches it, after the blocks before it were
// written: a bound may then depend on them (the LMS offset on the data scale S, a kernel
// constant on a data-derived parameter), and the caller undoes a refused load.
class Importer final : public StateVisitor {
 public:
  Importer(const SavedState& s, Pass pass) : s_(s), pass_(pass), info_(method(s.method)) {}
  void f32(const char* name, float* data, std::size_t n, const Bounds& b) override {
    const StatePlane& p = next(name, false, n);
    if (pass_ == Pass::load) check(p, b, [&](std::size_t i) { return double{p.f32[i]}; });
    if (pass_ != Pass::check) std::copy(p.f32.begin(), p.f32.end(), data);
  }
  void f64(const char* name, double* data, std::size_t n, const Bounds& b) override {
    const StatePlane& p = next(name, true, n);
    if (pass_ == Pass::load) check(p, b, [&](std::size_t i) { return p.f64[i]; });
    if (pass_ != Pass::check) std::copy(p.f64.begin(), p.f64.end(), data);
  }
  void f64_whole(const char* name, double* v, double lo, double hi) override {
    const StatePlane& p = next(name, true, 1);
    const double x = p.f64[0];
    if (pass_ == Pass::load && (!(x >= lo && x <= hi) || std::floor(x) != x))
      throw DataError("state block '" + p.name + "' holds " + format_number(x) +
                      ", which is not a whole number in [" + format_number(lo) + ", " +
                      format_number(hi) + "]");
    if (pass_ != Pass::check) *v = x;
  }
  void optional_param(const char* name, double* t) override {
    const StatePlane& p = next(name, true, 2);
    if (pass_ == Pass::load) check_optional(p);
    if (pass_ != Pass::check) std::copy(p.f64.begin(), p.f64.end(), t);
  }
  void started_flag(const char* name, double* v) override {
    f64_whole(name, v, 0, 1);
    if (pass_ != Pass::load) return;
    const bool started = *v != 0;
    if (started != (s_.frames > 0))
      throw DataError("state block '" + std::string(name) + "' holds " + format_number(*v) +
                      " while the state has seen " + std::to_string(s_.frames) +
                      " frames: the first frame sets it");
  }
  void covariance(const char* ab_name, const float* aa, const float* ab, const float* bb,
                  std::size_t n) override {
    if (pass_ != Pass::load) return;
    for (std::size_t i = 0; i < n; ++i) {
      const double paa = aa[i], pbb = bb[i], pab = ab[i];
      if (!(std::fabs(pab) <= 2 * std::sqrt(paa * pbb) + 1e-30))
        throw DataError("state block '" + std::string(ab_name) + "' holds " + format_number(pab) +
                        " at index " + std::to_string(i) + ", which no covariance with " +
                        format_number(paa) + " and " + format_number(pbb) +
                        " on its diagonal can hold");
    }
  }
  void finish() const {
    if (i_ != s_.planes.size())
      throw DataError("state has " + std::to_string(s_.planes.size() - i_) +
                      " unexpected block(s) from '" + s_.planes[i_].name + "' on");
  }

 private:
  const StatePlane& next(const char* name, bool f64, std::size_t n) {
    if (i_ >= s_.planes.size())
      throw DataError("state lacks block '" + std::string(name) + "' of " + s_.method);
    const StatePlane& p = s_.planes[i_++];
    if (p.name != name)
      throw DataError("state block " + std::to_string(i_ - 1) + " is '" + p.name + "', " +
                      s_.method + " expects '" + name + "'");
    if (p.is_f64 != f64 || p.size() != n)
      throw DataError("state block '" + p.name + "' holds " + std::to_string(p.size()) + " " +
                      (p.is_f64 ? "float64" : "float32") + " values, " + s_.method + " expects " +
                      std::to_string(n) + " " + (f64 ? "float64" : "float32"));
    return p;
  }

  [[noreturn]] void refuse(const StatePlane& p, std::size_t i, double x,
                           const std::string& why) const {
    throw DataError("state block '" + p.name + "' holds " + format_number(x) +
                    (p.size() > 1 ? " at index " + std::to_string(i) : std::string()) + ", " + why);
  }

  template <class Get>
  void check(const StatePlane& p, const Bounds& b, Get&& get) const {
    const std::size_t n = p.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double x = get(i);
      if (!std::isfinite(x)) refuse(p, i, x, "which is not finite");
      if (b.admits(x)) continue;
      const std::string from = b.source ? std::string(b.source) : std::string();
      // A value fixed by a parameter the state does not set: no stored value can match.
      if (std::isnan(b.lo))
        refuse(p, i, x,
               "while " + (from.empty() ? std::string("its source") : from) +
                   " of the state is not set");
      if (b.lo == b.hi)
        refuse(p, i, x,
               "while " + (from.empty() ? std::string("the state") : from) + " gives " +
                   format_number(b.lo));
      refuse(p, i, x,
             std::string("outside ") + (b.open_lo ? "(" : "[") + format_number(b.lo) + ", " +
                 format_number(b.hi) + "]" + (from.empty() ? std::string() : " (" + from + ")"));
    }
  }

  // A data-derived parameter: [present, value], present exactly when the header has the
  // parameter: the corrector was built from the header, so a block that disagrees with it
  // would leave it unlike a fresh one (scratch sized for a parameter it no longer has).
  void check_optional(const StatePlane& p) const {
    const double present = p.f64[0], x = p.f64[1];
    for (std::size_t i = 0; i < 2; ++i)
      if (!std::isfinite(p.f64[i])) refuse(p, i, p.f64[i], "which is not finite");
    if (present != 0 && present != 1) refuse(p, 0, present, "which is not a flag (0 or 1)");
    const auto h = find_param(s_.params, p.name);
    if (present == 0) {
      if (h)
        refuse(p, 0, present,
               "marking " + p.name + " absent while the state's header has " + p.name + " = " +
                   format_number(*h));
      return;
    }
    if (const ParamSpec* spec = spec_of(info_, p.name); spec && !(x >= spec->min && x <= spec->max))
      refuse(p, 1, x,
             "outside the range [" + format_number(spec->min) + ", " + format_number(spec->max) +
                 "] of " + spec->name);
    if (!h) refuse(p, 1, x, "while the state's header has no " + p.name);
    if (*h != x)
      refuse(p, 1, x, "while the state's header has " + p.name + " = " + format_number(*h));
  }

  const SavedState& s_;
  Pass pass_;
  const MethodInfo& info_;
  std::size_t i_ = 0;
};

}  // namespace

namespace detail {

void CorrectorBase::visit_state(StateVisitor&) {
  throw InvalidArgument(name() + ": this method cannot save or load its state");
}

SavedState CorrectorBase::save_state() const {
  SavedState s;
  s.method = name();
  s.params = effective_params();
  s.width = width_;
  s.height = height_;
  s.frames = frames_;
  Exporter ex(s.planes);
  // The visitor only reads: the const_cast lets one visit_state() serve both directions.
  const_cast<CorrectorBase*>(this)->visit_state(ex);
  return s;
}

void CorrectorBase::load_state(const SavedState& s) {
  if (s.method != name()) throw DataError("the state is of method " + s.method + ", not " + name());
  if (s.width != width_ || s.height != height_)
    throw DataError("the state is for " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                    " frames, not " + std::to_string(width_) + "x" + std::to_string(height_));
  if (s.frames < 0 || s.frames > kMaxStateFrames)
    throw DataError("the state's frame count " + std::to_string(s.frames) +
                    " is outside [0, 2^53]");
  const MethodInfo& info = method(name());
  // The header's parameters are checked like flags: known names, in their ranges.
  try {
    resolve_params(name(), info.params, s.params);
  } catch (const InvalidArgument& e) {
    throw DataError(std::string("the state's parameters are not valid: ") + e.what());
  }
  const ParamMap mine = effective_params();
  for (const ParamSpec& spec : info.params) {
    if (spec.shared) continue;
    const auto a = find_param(mine, spec.name), b = find_param(s.params, spec.name);
    // A data-derived parameter not derived yet here is taken from the state.
    if (!a) continue;
    if (!b)
      throw DataError("the state does not record " + spec.name +
                      " (saved by a version without it, or before it was derived); this "
                      "corrector has " +
                      format_number(*a));
    if (*a != *b)
      throw DataError("the state was saved with " + spec.name + " = " + format_number(*b) +
                      ", this corrector has " + format_number(*a));
  }
  Importer check(s, Pass::check);
  visit_state(check);
  check.finish();
  // The load pass checks each block as it writes it: the state as it was is kept to undo a
  // refused load, so a load is all or nothing.
  SavedState before;
  before.method = s.method;
  Exporter keep(before.planes);
  visit_state(keep);
  try {
    Importer load(s, Pass::load);
    visit_state(load);
  } catch (...) {
    Importer undo(before, Pass::undo);
    visit_state(undo);
    throw;
  }
  frames_ = s.frames;
  state_loaded();
}

}  // namespace detail

std::unique_ptr<Corrector> restore_corrector(const SavedState& s, const ParamMap& overrides,
                                             const MethodContext& ctx) {
  const MethodInfo* info = nullptr;
  for (const auto& m : methods())
    if (m.name == s.method) info = &m;
  if (!info) throw DataError("the state is of an unknown method '" + s.method + "'");
  if (s.width < 1 || s.height < 1) throw DataError("the state's frame shape is empty");
  // The corrector is allocated for the state's shape before its blocks are checked: the state
  // must hold a plane of that shape, so a small file cannot ask for a large corrector.
  const std::size_t pixels = static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height);
  bool has_plane = false;
  for (const auto& p : s.planes) has_plane = has_plane || p.size() == pixels;
  if (!has_plane)
    throw DataError("the state holds no plane of its " + std::to_string(s.width) + "x" +
                    std::to_string(s.height) + " frame shape");
  // Parameters at their default are left out: a parameter the configuration does not use is
  // refused when given, even at its default value.
  ParamMap given;
  for (const ParamSpec& spec : info->params) {
    const auto v = find_param(s.params, spec.name);
    if (!v || spec.shared) continue;
    if (spec.default_value && *spec.default_value == *v) continue;
    given[spec.name] = *v;
  }
  for (const auto& [k, v] : overrides) given[k] = v;
  MethodContext c = ctx;
  Calibration cal;
  if (info->calibration_of_state && !c.calibration) {
    // The state carries the calibration the method is built from.
    info->calibration_of_state(s, cal);
    c.calibration = &cal;
  }
  std::unique_ptr<Corrector> out;
  try {
    out = make_corrector(s.method, s.width, s.height, given, c);
  } catch (const InvalidArgument& e) {
    throw DataError(std::string("the state's parameters are not valid: ") + e.what());
  }
  out->load_state(s);
  return out;
}

}  // namespace irnuc
