// SPDX-License-Identifier: Apache-2.0
// Small shared pieces of the core: pixel type names, error formatting, parameter resolution.
#include <cmath>

#include "irnuc/error.hpp"
#include "irnuc/frame.hpp"
#include "irnuc/number_text.hpp"
#include "irnuc/params.hpp"

namespace irnuc {

const char* pixel_type_name(PixelType t) noexcept {
  switch (t) {
    case PixelType::u8: return "u8";
    case PixelType::u16: return "u16";
    case PixelType::f32: return "f32";
  }
  return "?";
}

PixelType parse_pixel_type(const std::string& s) {
  if (s == "u8" || s == "uint8") return PixelType::u8;
  if (s == "u16" || s == "uint16") return PixelType::u16;
  if (s == "f32" || s == "float32") return PixelType::f32;
  throw InvalidArgument("unknown pixel type '" + s + "' (expected u8, u16 or f32)");
}

template <class T>
static void convert_rows(ConstView<T> s, FrameView<float> d) noexcept {
  for (int y = 0; y < s.height; ++y) {
    const T* r = s.row(y);
    float* o = d.row(y);
    for (int x = 0; x < s.width; ++x) o[x] = static_cast<float>(r[x]);
  }
}

void to_float(AnyConstView src, FrameView<float> dst) {
  if (src.width != dst.width || src.height != dst.height)
    throw InvalidArgument("to_float: source and destination shapes differ");
  switch (src.type) {
    case PixelType::u8: convert_rows(src.as<std::uint8_t>(), dst); break;
    case PixelType::u16: convert_rows(src.as<std::uint16_t>(), dst); break;
    case PixelType::f32: convert_rows(src.as<float>(), dst); break;
  }
}

std::string format_error(const ErrorContext& ctx, const std::string& message) {
  std::string s;
  if (!ctx.path.empty()) s += ctx.path + ": ";
  if (ctx.frame >= 0) s += "frame " + std::to_string(ctx.frame) + ": ";
  return s + message;
}

std::string to_snake(const std::string& kebab) {
  std::string s = kebab;
  for (char& c : s)
    if (c == '-') c = '_';
  return s;
}

std::string to_kebab(const std::string& snake) {
  std::string s = snake;
  for (char& c : s)
    if (c == '_') c = '-';
  return s;
}

void throw_param_error(const std::string& message) { throw InvalidArgument(message); }

ParamMap resolve_params(const std::string& method, const std::vector<ParamSpec>& specs,
                        const ParamMap& given) {
  ParamMap out;
  for (const auto& [name, value] : given) {
    const ParamSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.name == name) spec = &s;
    if (!spec) {
      std::string known;
      for (const auto& s : specs) known += (known.empty() ? "" : ", ") + s.name;
      throw InvalidArgument(method + ": unknown parameter '" + name + "'" +
                            (known.empty() ? " (it takes none)" : " (known: " + known + ")"));
    }
    if (!std::isfinite(value) || value < spec->min || value > spec->max)
      throw InvalidArgument(method + ": " + name + " = " + format_number(value) + " is outside [" +
                            format_number(spec->min) + ", " + format_number(spec->max) + "]");
    if (spec->kind != ParamSpec::Kind::real && value != std::floor(value))
      throw InvalidArgument(method + ": " + name + " must be an integer, got " +
                            format_number(value));
    if (spec->odd && static_cast<long long>(value) % 2 == 0)
      throw InvalidArgument(method + ": " + name + " must be odd, got " + format_number(value));
    out[name] = value;
  }
  for (const auto& s : specs)
    if (!out.count(s.name) && s.default_value) out[s.name] = *s.default_value;
  return out;
}

}  // namespace irnuc
