// SPDX-License-Identifier: Apache-2.0
// The man page irnuc(1) written at build time from the CLI's help (cmake/irnuc_man.cmake): it
// has a section for every subcommand `irnuc --help` lists, each with that command's usage, and
// renders with man(1) into flags that can be typed as shown.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.hpp"

using irnuc::test::CliRun;
using irnuc::test::slurp;

namespace {

class ManPage : public irnuc::test::CliFixture {};

}  // namespace

#ifdef IRNUC_MAN_PAGE
TEST_F(ManPage, ListsEverySubcommand) {
  const std::string page = slurp(IRNUC_MAN_PAGE);
  ASSERT_FALSE(page.empty()) << IRNUC_MAN_PAGE;
  EXPECT_NE(page.find(".TH IRNUC 1"), std::string::npos);
  EXPECT_NE(page.find(".SH NAME\nirnuc \\- scene\\-based nonuniformity correction"),
            std::string::npos);
  CliRun r = run("--help");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto at = r.out.find("\nSubcommands:\n");
  ASSERT_NE(at, std::string::npos) << r.out;
  std::vector<std::string> names;
  std::istringstream in(r.out.substr(at + 14));
  std::string l;
  const std::regex entry("^  ([a-z][a-z0-9-]*) .*");
  std::smatch m;
  while (std::getline(in, l))
    if (std::regex_match(l, m, entry)) names.push_back(m[1]);
  // The commands the README documents are among them.
  for (const char* must : {"correct", "compare", "convert", "evaluate", "simulate", "calibrate",
                           "badpixels", "info", "methods", "formats", "report", "bench", "demo"})
    EXPECT_NE(std::find(names.begin(), names.end(), must), names.end()) << must << "\n" << r.out;
  for (const auto& n : names) {
    EXPECT_NE(page.find(".SS \"irnuc " + n + "\"\n"), std::string::npos) << n;
    std::string usage = "Usage: irnuc " + n + " [OPTIONS]";
    for (std::size_t p = usage.find('-'); p != std::string::npos; p = usage.find('-', p + 2))
      usage.replace(p, 1, "\\-");
    EXPECT_NE(page.find(usage), std::string::npos) << n;
  }
  // Rendered, the flags are plain ASCII hyphens (copied from the terminal, they work).
  if (std::system("command -v man >/dev/null 2>&1") != 0) return;
  const std::string cmd =
      "MANWIDTH=100 man -l '" IRNUC_MAN_PAGE "' >'" + (dir / "man.txt").string() + "' 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string text = slurp(dir / "man.txt");
  EXPECT_NE(text.find("irnuc correct [OPTIONS] IN"), std::string::npos) << text.substr(0, 2000);
  EXPECT_NE(text.find("--method TEXT=kalman-robust"), std::string::npos);
}
#endif
