// SPDX-License-Identifier: Apache-2.0
// `irnuc info`: shape, sample type, frame count and value range of a sequence, or what a saved
// filter state (.irnuc) holds.
#include <fmt/core.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/error.hpp"
#include "irnuc/number_text.hpp"
#include "progress.hpp"

namespace irnuc::cli {
namespace {

struct InfoArgs {
  std::string in;
  RawOptions raw;
  FramesOption frames;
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

// A state file: its method, shape, frames seen, parameters and every block's range.
void describe_state(const std::string& path) {
  const SavedState s = load_state_file(path);
  fmt::print("file:    {}\n", path);
  fmt::print("format:  irnuc filter state\n");
  fmt::print("method:  {}\n", s.method);
  fmt::print("shape:   {} x {} (width x height)\n", s.width, s.height);
  fmt::print("frames:  {} seen\n", s.frames);
  fmt::print("params: ");
  for (const auto& [k, v] : s.params) fmt::print(" {}={}", k, format_number(v));
  fmt::print("\n");
  fmt::print("blocks:\n");
  for (const StatePlane& p : s.planes) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double v = p.is_f64 ? p.f64[i] : static_cast<double>(p.f32[i]);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      sum += v;
    }
    if (p.size() == 0) {
      fmt::print("  {:<18} {} x 0\n", p.name, p.is_f64 ? "f64" : "f32");
    } else if (p.size() <= 4) {
      // Scalars, and data-derived parameters as [present, value].
      std::string vals;
      for (std::size_t i = 0; i < p.size(); ++i)
        vals +=
            (i ? ", " : "") + format_number(p.is_f64 ? p.f64[i] : static_cast<double>(p.f32[i]));
      fmt::print("  {:<18} {} = {}\n", p.name, p.is_f64 ? "f64" : "f32",
                 p.size() == 1 ? vals : "[" + vals + "]");
    } else {
      fmt::print("  {:<18} {} x {:<8} range {} .. {}, mean {}\n", p.name, p.is_f64 ? "f64" : "f32",
                 p.size(), format_number(lo), format_number(hi),
                 format_number(sum / static_cast<double>(p.size())));
    }
  }
}

void run(const InfoArgs& a) {
  // A .irnuc name is read as a state even when it is not one, so that what is wrong with it (a
  // FIFO, a damaged header) is said as a state's problem, not as an unknown sequence format.
  const std::string& in = a.in;
  if (is_state_file(in) || (in.size() > 6 && in.compare(in.size() - 6, 6, ".irnuc") == 0)) {
    describe_state(a.in);
    return;
  }
  const FrameRange fr = a.frames.range();
  auto reader = restrict_frames(open_sequence(a.in, a.raw.hints()), fr, a.in);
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
  if (fr.whole())
    fmt::print("frames:  {}{}\n", n,
               n == 0 ? " (empty: correct, evaluate and convert refuse it)" : "");
  else
    fmt::print("frames:  {} (frames {}..{})\n", n, fr.first, fr.first + n - 1);
  if (n > 0) {
    fmt::print("range:   {} .. {}\n", format_number(lo), format_number(hi));
    fmt::print("mean:    {}\n",
               format_number(sum / (static_cast<double>(n) * info.width * info.height)));
  }
}

void add(CLI::App& app) {
  auto a = std::make_shared<InfoArgs>();
  auto* c = app.add_subcommand(
      "info",
      "print a sequence's shape, sample type, frame count and value range, or describe a "
      "filter state (.irnuc)");
  c->add_option(
       "IN", a->in,
       "input sequence (" + formats_text(/*writing=*/false) + "), or a state file (.irnuc)")
      ->required();
  a->frames.add(c, "the frame count, range and mean are over these frames");
  a->raw.add(c);
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(50, add);

}  // namespace
}  // namespace irnuc::cli
