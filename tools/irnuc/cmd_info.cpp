// `irnuc info`: shape, sample type, frame count and value range of a sequence.
#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "cli_common.hpp"
#include "commands.hpp"
#include "irnuc/error.hpp"

namespace irnuc::cli {
namespace {

struct InfoArgs {
  std::string in;
  RawOptions raw;
};

template <class T>
void scan(ConstView<T> v, double& lo, double& hi, double& sum) {
  for (int y = 0; y < v.height; ++y) {
    const T* r = v.row(y);
    for (int x = 0; x < v.width; ++x) {
      const double d = static_cast<double>(r[x]);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
      sum += d;
    }
  }
}

void run(const InfoArgs& a) {
  auto reader = open_sequence(a.in, a.raw.hints());
  const SequenceInfo info = reader->info();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0;
  std::int64_t n = 0;
  AnyConstView v;
  Progress prog("irnuc info", info.frames);
  while (reader->next(v)) {
    switch (v.type) {
      case PixelType::u8: scan(v.as<std::uint8_t>(), lo, hi, sum); break;
      case PixelType::u16: scan(v.as<std::uint16_t>(), lo, hi, sum); break;
      case PixelType::f32: scan(v.as<float>(), lo, hi, sum); break;
    }
    prog.update(++n);
  }
  prog.finish();
  fmt::print("file:    {}\n", a.in);
  fmt::print("format:  {}\n", info.format);
  fmt::print("shape:   {} x {} (width x height)\n", info.width, info.height);
  fmt::print("dtype:   {}\n", pixel_type_name(info.type));
  fmt::print("frames:  {}{}\n", n,
             n == 0 ? " (empty: correct, evaluate and convert refuse it)" : "");
  if (n > 0) {
    fmt::print("range:   {} .. {}\n", num(lo), num(hi));
    fmt::print("mean:    {}\n", num(sum / (static_cast<double>(n) * info.width * info.height)));
  }
}

void add(CLI::App& app) {
  auto a = std::make_shared<InfoArgs>();
  auto* c = app.add_subcommand(
      "info", "print a sequence's shape, sample type, frame count and value range");
  c->add_option("IN", a->in, "input sequence (.npy, .tif, raw, folder, or -)")->required();
  a->raw.add(c);
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(50, add);

}  // namespace
}  // namespace irnuc::cli
