// `irnuc report`: the paper's figures and an HTML page for a correction run (Python, matplotlib).
#include <fmt/core.h>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "report_runner.hpp"

namespace irnuc::cli {
namespace {

struct ReportArgs {
  std::string raw, corrected, stats, truth, meta, out = "irnuc-report";
  std::string show_frames;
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
  c->add_option("-o,--output", a->out, "output folder")->capture_default_str();
  c->add_option("--show-frames", a->show_frames,
                "comma-separated 0-based frames to show raw | corrected side by side (e.g. "
                "100,500), besides a still and a moving frame picked from the raw's "
                "frame-to-frame differences; the correction map and sharpness are always shown");
  c->callback([a] {
    std::vector<std::string> extra;
    if (!a->show_frames.empty()) extra = {"--show-frames", a->show_frames};
    const std::string page = run_report(a->raw, a->corrected, a->stats, a->truth, a->out, a->meta,
                                        /*quiet=*/false, extra);
    fmt::print("report: {}\n", page);
  });
}

CommandRegistrar reg(60, add);

}  // namespace
}  // namespace irnuc::cli
