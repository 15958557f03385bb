// SPDX-License-Identifier: Apache-2.0
// Saving and restoring a corrector's state: the visitors over the method's state visit, the
// checks that make a load all-or-nothing, and restore_corrector().
#include "irnuc/state.hpp"

#include <cmath>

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

// Walks the blocks in order: with `write` false it only checks names, types, sizes and
// finiteness (throwing DataError), with `write` true it copies them into the visited memory.
// Values handed to a checking pass are left untouched.
class Importer final : public StateVisitor {
 public:
  Importer(const SavedState& s, bool write) : s_(s), write_(write) {}
  void f32(const char* name, float* data, std::size_t n) override {
    const StatePlane& p = next(name, false, n);
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(p.f32[i]))
        throw DataError("state block '" + p.name + "' holds a non-finite value at index " +
                        std::to_string(i));
    if (write_) std::copy(p.f32.begin(), p.f32.end(), data);
  }
  void f64(const char* name, double* data, std::size_t n) override {
    const StatePlane& p = next(name, true, n);
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(p.f64[i]))
        throw DataError("state block '" + p.name + "' holds a non-finite value at index " +
                        std::to_string(i));
    if (write_) std::copy(p.f64.begin(), p.f64.end(), data);
  }
  void f64_whole(const char* name, double* v, double lo, double hi) override {
    const StatePlane& p = next(name, true, 1);
    const double x = p.f64[0];
    if (!(x >= lo && x <= hi) || std::floor(x) != x)
      throw DataError("state block '" + p.name + "' holds " + format_number(x) +
                      ", which is not a whole number in [" + format_number(lo) + ", " +
                      format_number(hi) + "]");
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
  const SavedState& s_;
  bool write_;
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
  if (s.frames < 0) throw DataError("the state's frame count is negative");
  const MethodInfo& info = method(name());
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
