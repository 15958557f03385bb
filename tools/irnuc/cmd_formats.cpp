// SPDX-License-Identifier: Apache-2.0
// `irnuc formats`: the file formats of irnuc::io's catalogue (src/io/formats.cpp) with the
// extensions each reads and writes; the docs' format tables are this command's --markdown.
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/io.hpp"

namespace irnuc::cli {
namespace {

struct FormatsArgs {
  bool markdown = false;
};

// "`.a` `.b`" (Markdown) or ".a .b"; `none` when the list is empty.
std::string extensions(const std::vector<std::string>& ext, bool markdown, const char* none) {
  if (ext.empty()) return none;
  std::string s;
  for (const auto& e : ext) s += (s.empty() ? "" : " ") + (markdown ? "`" + e + "`" : e);
  return s;
}

void run(const FormatsArgs& a) {
  if (a.markdown)
    fmt::print(
        "| format | reads | writes | float32 | one frame per file |\n|---|---|---|---|---|\n");
  for (const auto& f : file_formats()) {
    // Raw input has no extension of its own: any name the other formats do not claim.
    const std::string reads = extensions(f.read_ext, a.markdown, "any other name, given its shape");
    const std::string writes = extensions(f.write_ext, a.markdown, "-");
    if (a.markdown)
      fmt::print("| {} | {} | {} | {} | {} |\n", f.name, reads, writes, f.floats ? "yes" : "no",
                 f.single_frame ? "yes" : "no");
    else
      fmt::print("{}: reads {}; writes {}{}{}\n", f.name, reads, writes,
                 f.floats ? "; float32" : "", f.single_frame ? "; one frame per file" : "");
  }
  if (!a.markdown) fmt::print("Reads: {}.\nWrites: {}.\n", formats_text(false), formats_text(true));
}

void add(CLI::App& app) {
  auto a = std::make_shared<FormatsArgs>();
  auto* c = app.add_subcommand("formats", "list the file formats and the extensions of each");
  c->add_flag("--markdown", a->markdown, "print a Markdown table");
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(56, add);

}  // namespace
}  // namespace irnuc::cli
