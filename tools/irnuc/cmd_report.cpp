// `irnuc report`: the paper's figures and an HTML page for a correction run (Python, matplotlib).
#include <fmt/core.h>
#include <memory>

#include "commands.hpp"
#include "report_runner.hpp"

namespace irnuc::cli {
namespace {

struct ReportArgs {
  std::string raw, corrected, stats, truth, meta, state, out = "irnuc-report";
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
  c->callback([a] {
    const std::string page = run_report(a->raw, a->corrected, a->stats, a->truth, a->out, a->meta,
                                        /*quiet=*/false, a->state);
    fmt::print("report: {}\n", page);
  });
}

CommandRegistrar reg(60, add);

}  // namespace
}  // namespace irnuc::cli
