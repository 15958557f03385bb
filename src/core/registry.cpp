// The method registry: every corrector by name with its parameter table, and the base class.
#include <cmath>
#include <limits>

#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"
#include "irnuc/kalman.hpp"
#include "irnuc/kalman_dg.hpp"
#include "irnuc/kalman_robust.hpp"
#include "irnuc/two_point.hpp"
#include "methods_internal.hpp"

namespace irnuc {

Corrector::Corrector(int width, int height) : width_(width), height_(height) {
  if (width < 1 || height < 1)
    throw InvalidArgument("frame shape " + std::to_string(width) + "x" + std::to_string(height) +
                          " is empty");
}

Diagnostics Corrector::diagnostics() const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {nan, nan, nan, nan, nan, nan, nan, nan};
}

void Corrector::check_shape(const AnyConstView& in, const FrameView<float>& out) const {
  if (in.width != width_ || in.height != height_)
    throw InvalidArgument(name() + ": frame is " + std::to_string(in.width) + "x" +
                              std::to_string(in.height) + ", the corrector was built for " +
                              std::to_string(width_) + "x" + std::to_string(height_),
                          {"", frames_});
  if (out.width != width_ || out.height != height_)
    throw InvalidArgument(name() + ": output frame shape differs from the input's", {"", frames_});
  if (!in.data || !out.data) throw InvalidArgument(name() + ": null frame data", {"", frames_});
}

static MethodInfo kalman_info() {
  MethodInfo m;
  m.name = "kalman";
  m.summary = "per-pixel Kalman filter of gain and bias with a local-mean irradiance (the paper)";
  m.citation =
      "S. K. Sobarzo, S. N. Torres, Real-Time Kalman Filtering for Nonuniformity Correction on "
      "Infrared Image Sequences: Performance and Analysis, CIARP 2005, LNCS 3773, eqs 1-7";
  m.params = KalmanParams::specs();
  m.make = [](int w, int h, const ParamMap& p, const MethodContext& ctx) -> std::unique_ptr<Corrector> {
    KalmanParams kp = KalmanParams::from_map(p);
    kp.probe_x = ctx.probe_x;
    kp.probe_y = ctx.probe_y;
    return std::make_unique<KalmanCorrector>(w, h, kp);
  };
  return m;
}

static MethodInfo kalman_dg_info() {
  MethodInfo m;
  m.name = "kalman-dg";
  m.summary = "the paper's Kalman filter with de-ghosting: temporal update gate, gain reverting "
              "to 1, edge-aware noise, border-symmetric local mean";
  m.citation = "Sobarzo & Torres, CIARP 2005 (eqs 1-7), extended as in docs/methods.md, kalman-dg";
  m.params = KalmanDgParams::specs();
  m.make = [](int w, int h, const ParamMap& p, const MethodContext& ctx) -> std::unique_ptr<Corrector> {
    KalmanDgParams kp = KalmanDgParams::from_map(p);
    kp.probe_x = ctx.probe_x;
    kp.probe_y = ctx.probe_y;
    return std::make_unique<KalmanDgCorrector>(w, h, kp);
  };
  return m;
}

static MethodInfo kalman_robust_info() {
  MethodInfo m;
  m.name = "kalman-robust";
  m.summary = "the default: the paper's Kalman filter with a structure-aware motion gate, gain "
              "reverting to 1, edge-aware noise, bounded output and destriping; SIMD, threaded";
  m.citation = "Sobarzo & Torres, CIARP 2005 (eqs 1-7), extended as in docs/methods.md, kalman-robust";
  m.params = KalmanRobustParams::specs();
  m.make = [](int w, int h, const ParamMap& p, const MethodContext& ctx) -> std::unique_ptr<Corrector> {
    KalmanRobustParams kp = KalmanRobustParams::from_map(p);
    kp.probe_x = ctx.probe_x;
    kp.probe_y = ctx.probe_y;
    return std::make_unique<KalmanRobustCorrector>(w, h, kp);
  };
  return m;
}

static MethodInfo two_point_info() {
  MethodInfo m;
  m.name = "two-point";
  m.summary = "two-point blackbody calibration: per-pixel gain and offset from cold and hot "
              "uniform sequences (needs a calibration file)";
  m.citation = "G. Holst, CCD Arrays, Cameras and Displays, SPIE Press 1996 (two-point correction)";
  m.make = [](int w, int h, const ParamMap&, const MethodContext& ctx) -> std::unique_ptr<Corrector> {
    if (!ctx.calibration)
      throw InvalidArgument("two-point: a calibration is required (irnuc calibrate, then "
                            "--calibration FILE)");
    return std::make_unique<TwoPointCorrector>(w, h, *ctx.calibration);
  };
  return m;
}

const std::vector<MethodInfo>& methods() {
  static const std::vector<MethodInfo> all = [] {
    std::vector<MethodInfo> v;
    v.push_back(kalman_robust_info());
    v.push_back(kalman_info());
    v.push_back(kalman_dg_info());
    v.push_back(two_point_info());
    detail::add_rival_methods(v);
    return v;
  }();
  return all;
}

const MethodInfo& method(const std::string& name) {
  std::string known;
  for (const auto& m : methods()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  throw InvalidArgument("unknown method '" + name + "' (known: " + known + ")");
}

std::unique_ptr<Corrector> make_corrector(const std::string& name, int width, int height,
                                          const ParamMap& params, const MethodContext& ctx) {
  const MethodInfo& m = method(name);
  return m.make(width, height, resolve_params(m.name, m.params, params), ctx);
}

}  // namespace irnuc
