// SPDX-License-Identifier: Apache-2.0
// Shortest round-trip number text (see irnuc/number_text.hpp).
#include "irnuc/number_text.hpp"

#include <charconv>
#include <cmath>

namespace irnuc {
namespace {

template <class T>
std::string shortest(T v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

}  // namespace

std::string format_number(double v) { return shortest(v); }
std::string format_number(float v) { return shortest(v); }

}  // namespace irnuc
