// SPDX-License-Identifier: Apache-2.0
// `irnuc calibrate`: two-point (blackbody) calibration from a cold and a hot uniform sequence.
#include <memory>

#include <fmt/core.h>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/error.hpp"
#include "irnuc/output_guard.hpp"
#include "irnuc/two_point.hpp"
#include "progress.hpp"

namespace irnuc::cli {
namespace {

struct CalibrateArgs {
  std::string cold, hot, out;
  RawOptions raw;
};

Frame<double> temporal_mean(const std::string& path, const RawHints& hints) {
  auto reader = open_sequence(path, hints);
  const SequenceInfo& info = reader->info();
  TemporalMean acc(info.width, info.height);
  AnyConstView v;
  while (reader->next(v)) acc.add(v);
  if (acc.count() == 0) throw DataError("the sequence holds no frames", {path, -1});
  return acc.mean();
}

void run(const CalibrateArgs& a) {
  protect_inputs({a.cold, a.hot});
  check_single_stdin({{"--cold", a.cold}, {"--hot", a.hot}});
  const Frame<double> cold = temporal_mean(a.cold, a.raw.hints());
  const Frame<double> hot = temporal_mean(a.hot, a.raw.hints());
  if (cold.width() != hot.width() || cold.height() != hot.height())
    throw DataError("hot sequence is " + std::to_string(hot.width()) + "x" +
                        std::to_string(hot.height()) + " but the cold one is " +
                        std::to_string(cold.width()) + "x" + std::to_string(cold.height()),
                    {a.hot, -1});
  Calibration cal;
  try {
    cal = two_point_calibration(cold, hot);
  } catch (const InvalidArgument& e) {
    throw DataError(e.message(), {a.hot, -1});
  }
  save_calibration(a.out, cal);
  if (!quiet())
    fmt::print(stderr, "irnuc calibrate: {}x{} calibration -> {}\n", cold.width(), cold.height(),
               a.out);
}

void add(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  auto* c = app.add_subcommand(
      "calibrate",
      "two-point blackbody calibration: per-pixel gain and offset from a cold and a "
      "hot uniform sequence");
  c->add_option("--cold", a->cold, "sequence of a uniform cold blackbody")->required();
  c->add_option("--hot", a->hot, "sequence of a uniform hot blackbody")->required();
  c->add_option("-o,--output", a->out, "calibration file to write (.npy, float32 (2, h, w))")
      ->required();
  a->raw.add(c);
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(40, add);

}  // namespace
}  // namespace irnuc::cli
