// SPDX-License-Identifier: Apache-2.0
// Internal: a MethodInfo made from a method's parameter struct (its ParamTable) and corrector.
#pragma once

#include <memory>
#include <string>

#include "irnuc/corrector.hpp"

namespace irnuc::detail {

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
    if constexpr (requires { p.probe_x; }) {
      p.probe_x = ctx.probe_x;
      p.probe_y = ctx.probe_y;
    }
    return std::make_unique<C>(w, h, p);
  };
  return m;
}

}  // namespace irnuc::detail
