// SPDX-License-Identifier: Apache-2.0
// Internal: a MethodInfo made from a method's parameter struct (its ParamTable) and corrector.
#pragma once

#include <algorithm>
#include <memory>
#include <string>

#include "irnuc/corrector.hpp"
#include "irnuc/error.hpp"

namespace irnuc::detail {

/// Refuses a window side the caller gave (parameter `param` of `method`, pixels) that is wider
/// than the width×height frame: its local statistics would be the frame's own (issue 11: `kalman`
/// with mask 127 on 64×64 diverged). Defaults are not checked: on a frame smaller than the
/// default window the clipped window is the paper's rule and stays.
inline void check_window(const std::string& method, const std::string& param, double side,
                         int width, int height) {
  if (side > width || side > height)
    throw InvalidArgument(method + ": " + param + " " + std::to_string(static_cast<int>(side)) +
                          " is wider than the " + std::to_string(width) + "x" +
                          std::to_string(height) + " frame (at most " +
                          std::to_string(std::min(width, height)) + " for it)");
}

/// The registry entry of a method whose parameters are P (with `static const ParamTable<P>&
/// table()`) and whose corrector C is built as C(width, height, P). P's probe_x/probe_y, when
/// present, take the context's probe pixel, and the entry then reports probe diagnostics.
template <class P, class C>
MethodInfo define_method(std::string name, std::string summary, std::string citation) {
  MethodInfo m;
  m.name = std::move(name);
  m.summary = std::move(summary);
  m.citation = std::move(citation);
  m.params = P::table().specs();
  m.probe = requires(P p) { p.probe_x; };
  m.resolve = [n = m.name](const ParamMap& given) {
    P::table().read(n, given);
    return resolve_params(n, P::table().specs(), given);
  };
  m.make = [n = m.name](int w, int h, const ParamMap& given,
                        const MethodContext& ctx) -> std::unique_ptr<Corrector> {
    P p = P::table().read(n, given);
    for (const char* win : {"mask", "var-mask"})
      if (auto it = given.find(win); it != given.end()) check_window(n, win, it->second, w, h);
    if constexpr (requires { p.probe_x; }) {
      p.probe_x = ctx.probe_x;
      p.probe_y = ctx.probe_y;
    }
    return std::make_unique<C>(w, h, p);
  };
  return m;
}

}  // namespace irnuc::detail
