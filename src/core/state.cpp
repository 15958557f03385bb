// SPDX-License-Identifier: Apache-2.0
// Saving and restoring a corrector's state: the visitors over the method's state visit, the
// checks that make a load all-or-nothing, and restore_corrector().
#include "irnuc/state.hpp"

#include <cmath>
#include <limits>

#include "corrector_base.hpp"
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
  void f32(const char* name, float* data, std::size_t n) override {
    StatePlane p;
    p.name = name;
    p.f32.assign(data, data + n);
    out_.push_back(std::move(p));
  }
  void f64(const char* name, double* data, std::size_t n) override {
    StatePlane p;
    p.name = name;
    p.is_f64 = true;
    p.f64.assign(data, data + n);
    out_.push_back(std::move(p));
  }

 private:
  std::vector<StatePlane>& out_;
};

// Physical bounds of the state blocks, by name: a state file is untrusted input (its CRC is
// no authenticity check), so values that no run of the method can produce are refused before
// they reach a kernel. The bounds are wide enough for any real state: levels (offsets, means,
// references) within 2^20 times the widest integer input range, gains of the sensor model in
// (0, 10] (the LMS model gain 1/max(g, 10^-3) and a two-point calibration's gain up to 10^3),
// variances non-negative and bounded so that the filter's products stay within float32.
constexpr double kInputRange = 65536;               // DN: the 16-bit input range
constexpr double kLevel = 1048576.0 * kInputRange;  // 2^36 DN
constexpr double kLevelVar = kLevel * kLevel;       // 2^72 DN^2
constexpr double kGainVar = 1e6;                    // a gain's variance
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Bound {
  const char* name;
  double lo, hi;
  bool lo_open;  // lo itself is refused
};

constexpr Bound kBounds[] = {
    {"gain", 0, 10, true},
    {"offset", -kLevel, kLevel, false},
    {"p-gain", 0, kGainVar, false},
    {"p-bias", 0, kLevelVar, false},
    {"p-cross", -kLevel, kLevel, false},  // and |P_AB| ≤ 2·sqrt(P_AA·P_BB), checked with P_BB
    {"y-ref", -kLevel, kLevel, false},
    {"t-ref", -kLevel, kLevel, false},
    {"low-pass", -kLevel, kLevel, false},
    {"mean", -kLevel, kLevel, false},
    {"deviation", 0, kLevel, false},
    {"destripe-columns", -kLevel, kLevel, false},
    {"destripe-rows", -kLevel, kLevel, false},
    {"correction-gain", -1e3, 1e3, false},
    {"correction-offset", -kLevel, kLevel, false},  // in units of S: also |o|·S ≤ 2^36
    {"gate-reference", -kLevel, kLevel, false},
    {"updated-fraction", 0, 1, false},
    {"c-s2", 0.25, kLevelVar, false},  // at least the square of half a quantisation step
};

// Per-method exceptions to kBounds (the planes those methods derive differently).
struct MethodBound {
  const char* method;
  Bound b;
};
constexpr MethodBound kMethodBounds[] = {
    {"lms", {"gain", 0, 1e3, true}},
    {"gated-lms", {"gain", 0, 1e3, true}},
    {"two-point", {"gain", 0, 1e3, true}},
    // cs rewrites its gain and offset from the mean and deviation on every frame.
    {"cs", {"gain", 0, kInf, true}},
    {"cs", {"offset", -kInf, kInf, false}},
};

// Kernel constants fixed on the first frame: each must equal what the state's own parameters
// give, as float (the name of the parameter, or the value it takes when the method has none).
struct Derived {
  const char* name;
  const char* param;
  double absent;
};
constexpr Derived kDerived[] = {
    {"c-alpha", "alpha", 0},
    {"c-beta", "beta", 0},
    {"c-r", "noise-var", 0},
    {"c-q-gain", "q-gain", 0},
    {"c-q-bias", "q-bias", 0},
    {"c-edge", "edge-weight", 0},
    {"c-gate-structure", "gate-structure", 0},
    {"c-revert", "mean-revert", 1},
    {"c-gate-on-mean", "gate-source", 1},
    {"c-predict", "gate-predict", 0},
};

// The LMS engine's working scalars and the parameters they take their value from.
struct LmsScalar {
  const char* name;
  const char* param;
  double absent;
};
constexpr LmsScalar kLmsScalars[] = {{"s", "scale", 1}, {"v", "var-ref", 1}, {"t", "threshold", 0}};

const ParamSpec* spec_of(const MethodInfo& info, const std::string& name) {
  for (const auto& p : info.params)
    if (p.name == name) return &p;
  return nullptr;
}

// Walks the blocks in order: with `write` false it only checks names, types, sizes, finiteness
// and the bounds above (throwing DataError), with `write` true it copies them into the visited
// memory. Values handed to a checking pass are left untouched.
class Importer final : public StateVisitor {
 public:
  Importer(const SavedState& s, bool write) : s_(s), write_(write), info_(method(s.method)) {}
  void f32(const char* name, float* data, std::size_t n) override {
    const StatePlane& p = next(name, false, n);
    if (!write_) check(p, [&](std::size_t i) { return static_cast<double>(p.f32[i]); });
    if (write_) std::copy(p.f32.begin(), p.f32.end(), data);
  }
  void f64(const char* name, double* data, std::size_t n) override {
    const StatePlane& p = next(name, true, n);
    if (!write_) check(p, [&](std::size_t i) { return p.f64[i]; });
    if (write_) std::copy(p.f64.begin(), p.f64.end(), data);
  }
  void f64_whole(const char* name, double* v, double lo, double hi) override {
    const StatePlane& p = next(name, true, 1);
    const double x = p.f64[0];
    if (!(x >= lo && x <= hi) || std::floor(x) != x)
      throw DataError("state block '" + p.name + "' holds " + format_number(x) +
                      ", which is not a whole number in [" + format_number(lo) + ", " +
                      format_number(hi) + "]");
    if (!write_) check(p, [&](std::size_t) { return x; });
    if (write_) *v = x;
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
  void check(const StatePlane& p, Get&& get) {
    const std::size_t n = p.size();
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(get(i))) refuse(p, i, get(i), "which is not finite");
    if (p.name == "initialised" && n == 1) {
      has_init_ = true;
      initialised_ = get(0) != 0;
    }
    // A state that has not started (no frame yet, or not initialised) holds zero planes that the
    // first frame overwrites: only finiteness applies to them.
    const bool live = has_init_ ? initialised_ : s_.frames > 0;
    if (const Bound* b = live ? bound_of(p.name) : nullptr)
      for (std::size_t i = 0; i < n; ++i) {
        const double x = get(i);
        if (!(b->lo_open ? x > b->lo : x >= b->lo) || !(x <= b->hi))
          refuse(p, i, x,
                 std::string("outside ") + (b->lo_open ? "(" : "[") + format_number(b->lo) + ", " +
                     format_number(b->hi) + "]");
      }
    const ParamSpec* spec = spec_of(info_, p.name);
    if (spec && n == 2) check_optional(p, *spec);
    if (spec && n == 1) check_param_value(p, 0, p.f64.empty() ? p.f32[0] : p.f64[0], *spec);
    if (p.name == "s" && n == 1) scale_ = get(0);
    if (live && p.name == "correction-offset")
      for (std::size_t i = 0; i < n; ++i)
        if (!(std::fabs(get(i)) * scale_ <= kLevel))
          refuse(p, i, get(i),
                 "which times the data scale S = " + format_number(scale_) + " exceeds 2^36");
    if (live && p.name == "p-bias") check_covariance();
    if (initialised_ && n == 1) check_derived(p, get(0));
  }

  const Bound* bound_of(const std::string& name) const {
    for (const auto& m : kMethodBounds)
      if (s_.method == m.method && name == m.b.name) return &m.b;
    for (const auto& b : kBounds)
      if (name == b.name) return &b;
    return nullptr;
  }

  void check_param_value(const StatePlane& p, std::size_t i, double x, const ParamSpec& spec) {
    if (!(x >= spec.min && x <= spec.max))
      refuse(p, i, x,
             "outside the range [" + format_number(spec.min) + ", " + format_number(spec.max) +
                 "] of " + spec.name);
    const auto h = find_param(s_.params, spec.name);
    if (h && *h != x)
      refuse(p, i, x, "while the state's header has " + spec.name + " = " + format_number(*h));
  }

  // A data-derived parameter: [present, value].
  void check_optional(const StatePlane& p, const ParamSpec& spec) {
    const double present = p.f64[0];
    if (present != 0 && present != 1) refuse(p, 0, present, "which is not a flag (0 or 1)");
    if (present == 1) check_param_value(p, 1, p.f64[1], spec);
  }

  // The covariance P = [[P_AA, P_AB], [P_AB, P_BB]] is positive semi-definite in any real run;
  // a factor of two leaves room for float rounding of a nearly singular P.
  void check_covariance() const {
    const StatePlane *a = s_.find("p-gain"), *c = s_.find("p-cross"), *b = s_.find("p-bias");
    if (!a || !b || !c || a->size() != b->size() || c->size() != b->size() || a->is_f64 ||
        b->is_f64 || c->is_f64)
      return;
    for (std::size_t i = 0; i < b->size(); ++i) {
      const double paa = a->f32[i], pbb = b->f32[i], pab = c->f32[i];
      if (!(std::fabs(pab) <= 2 * std::sqrt(paa * pbb) + 1e-30))
        refuse(*c, i, pab,
               "which no covariance with P_AA = " + format_number(paa) +
                   " and P_BB = " + format_number(pbb) + " can hold");
    }
  }

  double param_or(const char* name, double absent) const {
    const auto v = find_param(s_.params, name);
    if (v) return *v;
    return absent;
  }

  void check_derived(const StatePlane& p, double x) const {
    for (const auto& d : kDerived) {
      if (p.name != d.name) continue;
      const bool has = spec_of(info_, d.param) != nullptr;
      const double want = static_cast<float>(has ? param_or(d.param, kInf) : d.absent);
      if (x != want)
        refuse(p, 0, x,
               std::string("while the state's parameters give ") + format_number(want) +
                   (has ? std::string(" (") + d.param + ")" : std::string()));
    }
    if (p.name == "c-clamp") {
      const double want = spec_of(info_, "innovation-limit")
                              ? static_cast<float>(param_or("innovation-limit", kInf) *
                                                   std::sqrt(param_or("noise-var", kInf)))
                              : 0.0;
      if (x != want)
        refuse(p, 0, x,
               "while innovation-limit·sqrt(noise-var) of the state is " + format_number(want));
    }
    for (const auto& l : kLmsScalars) {
      if (p.name != l.name) continue;
      const auto v = find_param(s_.params, l.param);
      const double want = v ? *v : l.absent;
      if (x != want)
        refuse(p, 0, x, std::string("while the state's ") + l.param + " is " + format_number(want));
    }
  }

  const SavedState& s_;
  bool write_;
  const MethodInfo& info_;
  std::size_t i_ = 0;
  bool has_init_ = false, initialised_ = false;
  double scale_ = 1;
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
    if (!b || *a != *b)
      throw DataError("the state was saved with " + spec.name + " = " +
                      (b ? format_number(*b) : std::string("auto")) + ", this corrector has " +
                      format_number(*a));
  }
  Importer check(s, false);
  visit_state(check);
  check.finish();
  Importer write(s, true);
  visit_state(write);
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
  if (info->needs_calibration && !c.calibration) {
    // two-point: the state's planes are the calibration.
    const StatePlane *g = s.find("gain"), *o = s.find("offset");
    const std::size_t n = static_cast<std::size_t>(s.width) * s.height;
    if (!g || !o || g->is_f64 || o->is_f64 || g->size() != n || o->size() != n)
      throw DataError("the two-point state lacks its gain and offset planes");
    cal = {Frame<float>(s.width, s.height), Frame<float>(s.width, s.height)};
    std::copy(g->f32.begin(), g->f32.end(), cal.gain.data());
    std::copy(o->f32.begin(), o->f32.end(), cal.offset.data());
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
