// SPDX-License-Identifier: Apache-2.0
// `irnuc badpixels`: a static map of dead, hot and blinking pixels from a flat field or from a
// sequence's temporal statistics.
#include <fmt/core.h>
#include <memory>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/bad_pixels.hpp"
#include "irnuc/error.hpp"
#include "irnuc/output_guard.hpp"
#include "irnuc/pipeline.hpp"
#include "progress.hpp"

namespace irnuc::cli {
namespace {

struct BadPixelsArgs {
  std::string in, out, from = "sequence";
  BadPixelOptions opt;
  RawOptions raw;
};

void run(const BadPixelsArgs& a) {
  protect_inputs({a.in});
  if (a.from != "flat" && a.from != "sequence")
    throw InvalidArgument("--from must be flat or sequence, got '" + a.from + "'");
  BadPixelOptions opt = a.opt;
  opt.flat = a.from == "flat";
  auto reader = open_sequence(a.in, a.raw.hints());
  const SequenceInfo info = reader->info();
  BadPixelDetector det(info.width, info.height, opt.flat);
  AnyConstView v;
  Progress prog("irnuc badpixels", info.frames);
  while (reader->next(v)) {
    det.add(v);
    prog.update(det.frames());
  }
  prog.finish();
  if (det.frames() == 0) throw DataError("the input holds no frames", {a.in, -1});
  const Frame<std::uint8_t> map = det.detect(opt);
  long long count[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < map.pixels(); ++i) ++count[map.data()[i] & 3];
  save_bad_pixel_map(a.out, map.view());
  const long long bad = count[1] + count[2] + count[3];
  if (!quiet())
    fmt::print(stderr,
               "irnuc badpixels: {} frames {}x{} ({}): {} bad pixels ({:.3f} %): {} dead, {} hot, "
               "{} blinking -> {}\n",
               det.frames(), info.width, info.height, a.from, bad,
               100.0 * static_cast<double>(bad) / static_cast<double>(map.pixels()), count[1],
               count[2], count[3], a.out);
}

void add(CLI::App& app) {
  auto a = std::make_shared<BadPixelsArgs>();
  auto* c = app.add_subcommand(
      "badpixels",
      "find dead, hot and blinking pixels and write a bad-pixel map for `correct --bad-pixels`");
  c->add_option("IN", a->in, "input sequence (any format correct reads)")->required();
  c->add_option("-o,--output", a->out,
                "map to write: .png/.pgm/.tif (8-bit, 0 good, 85 dead, 170 hot, 255 blinking) or "
                ".npy (uint8 codes 0..3); nonzero = bad")
      ->required();
  c->add_option("--from", a->from,
                "flat: IN shows a uniform scene (shutter, blackbody; one frame is enough), the "
                "temporal mean is the response and the temporal std the noise; sequence: IN is "
                "a scene, blinking is judged on the residual to the 8-neighbour mean")
      ->check(CLI::IsMember({"flat", "sequence"}))
      ->capture_default_str();
  const std::string z =
      " (robust z: difference to the median of the window around the pixel, "
      "over 1.4826 * MAD of those differences in the frame)";
  c->add_option("--hot", a->opt.hot_z, "hot: z of the temporal mean above this" + z)
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--dead", a->opt.dead_z, "dead: z of the temporal mean below minus this")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--blink", a->opt.blink_z,
                "blinking: z of the RMS frame-to-frame jump of the sample (flat) or of its "
                "residual to the 8-neighbour mean (sequence) above this; needs 2 frames or more")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--stuck", a->opt.stuck_fraction,
                "dead (stuck): temporal std below this fraction of the window's median std; 0 "
                "disables; needs 2 frames or more")
      ->check(CLI::Range(0.0, 0.999))
      ->capture_default_str();
  c->add_option("--min-std", a->opt.min_std,
                "stuck pixels are only judged where the window's median temporal std is at "
                "least this (DN): a still, noiseless scene has no std to compare with")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--isolation", a->opt.isolation,
                "sequence only: a pixel's |z| must be the largest of its 3x3 and exceed this "
                "times the second largest of its 8 neighbours (scene edges make lines of large "
                "z, a defect stands alone); 0 disables")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--window", a->opt.window, "side of the median window (odd pixels, 3..31)")
      ->check(CLI::Range(3, 31))
      ->capture_default_str();
  a->raw.add(c);
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(42, add);

}  // namespace
}  // namespace irnuc::cli
