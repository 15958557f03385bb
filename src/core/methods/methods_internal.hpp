// SPDX-License-Identifier: Apache-2.0
// Internal: the list of registered methods. Each method's file ends with IRNUC_REGISTER_METHOD
// (method_def.hpp), which defines detail::ID_method(); registering it is one X(ID) line here.
#pragma once

#include <memory>
#include <string>

#include "irnuc/corrector.hpp"

// Display order of methods(): the default, the paper's filter and its other variants,
// calibration, then the rivals.
#define IRNUC_METHODS(X) \
  X(kalman_robust)       \
  X(kalman)              \
  X(kalman_dg)           \
  X(two_point)           \
  X(cs)                  \
  X(lms)                 \
  X(gated_lms)           \
  X(highpass)            \
  X(kalman_mr)           \
  X(structured)

namespace irnuc::detail {

#define IRNUC_METHOD_DECLARE(id)                                                  \
  MethodInfo id##_method();                                                       \
  std::unique_ptr<Corrector> id##_any_window(int w, int h, const ParamMap& given, \
                                             const MethodContext& ctx);
IRNUC_METHODS(IRNUC_METHOD_DECLARE)
#undef IRNUC_METHOD_DECLARE

/// make_corrector() without refusing window sides wider than the frame: for tests of the
/// clipped window on frames smaller than it.
std::unique_ptr<Corrector> make_corrector_any_window(const std::string& name, int width, int height,
                                                     const ParamMap& params,
                                                     const MethodContext& ctx = {});
template <class P>
requires requires { P::table(); }
std::unique_ptr<Corrector> make_corrector_any_window(const std::string& name, int width, int height,
                                                     const P& params, MethodContext ctx = {}) {
  if constexpr (requires { params.probe_x; }) {
    ctx.probe_x = params.probe_x;
    ctx.probe_y = params.probe_y;
  }
  return make_corrector_any_window(name, width, height, P::table().changed(params), ctx);
}

}  // namespace irnuc::detail
