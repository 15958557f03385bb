// SPDX-License-Identifier: Apache-2.0
// `irnuc report`: the paper's figures and an HTML page for a correction run (Python, matplotlib).
#include <fmt/core.h>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "report_runner.hpp"

namespace irnuc::cli {
namespace {

struct ReportArgs {
  std::string raw, corrected, stats, truth, meta, show, state, out = "irnuc-report";
  FramesOption frames;
};

void add(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  auto* c = app.add_subcommand(
      "report", "PNG figures like the paper's (frames, P, K, RMSE, Q) and an HTML page");
  c->add_option("--raw", a->raw, "raw sequence")->required();
  c->add_option("--corrected", a->corrected, "corrected sequence")->required();
  c->add_option("--stats", a->stats, "per-frame stats CSV from `irnuc correct --stats`")
      ->required();
  c->add_option("--truth", a->truth, "truth sequence (adds RMSE and Q figures)");
  c->add_option("--meta", a->meta, "run metadata JSON from `irnuc correct --meta`");
  c->add_option("--state", a->state,
                "saved filter state (.irnuc from --state-out): adds its gain and offset maps");
  c->add_option("-o,--output", a->out, "output folder")->capture_default_str();
  a->frames.add(c,
                "of the raw input (and the truth) the report covers; --corrected and --stats "
                "hold either the whole sequence or exactly this range (from `irnuc correct "
                "--frames A:B`)");
  c->add_option("--show-frames", a->show,
                "comma-separated frame numbers to draw, 0-based as in the raw input (default: "
                "the range's frames 9, 99, 999... (the paper's 10th, 100th...) and its last); "
                "each is also drawn raw | corrected side by side, besides a still and a moving "
                "frame picked from the raw's frame-to-frame differences")
      ->type_name("N,N,...");
  c->callback([a] {
    std::vector<std::string> extra;
    if (!a->frames.text.empty()) extra.insert(extra.end(), {"--frames", a->frames.text});
    if (!a->show.empty()) extra.insert(extra.end(), {"--show-frames", a->show});
    const std::string page = run_report(a->raw, a->corrected, a->stats, a->truth, a->out, a->meta,
                                        /*quiet=*/false, extra, a->state);
    fmt::print("report: {}\n", page);
  });
}

CommandRegistrar reg(60, add);

}  // namespace
}  // namespace irnuc::cli
