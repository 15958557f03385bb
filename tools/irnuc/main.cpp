// SPDX-License-Identifier: Apache-2.0
// irnuc command-line entry point: subcommands, and exceptions mapped to exit statuses.
#include <fcntl.h>
#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/error.hpp"
#include "irnuc/io.hpp"
#include "irnuc/output_guard.hpp"
#include "progress.hpp"
#include "typo_hints.hpp"
#ifdef IRNUC_HAVE_VIDEO
#include "irnuc/video.hpp"
#endif

namespace irnuc::cli {

static std::vector<std::pair<int, AddCommand>>& registry() {
  static std::vector<std::pair<int, AddCommand>> r;
  return r;
}

CommandRegistrar::CommandRegistrar(int order, AddCommand add) {
  registry().emplace_back(order, add);
}

// A descriptor 0, 1 or 2 closed by the parent would be handed to the first file irnuc opens
// (an output temporary then read back as stdin, or diagnostics written into it): hold each
// closed one open on /dev/null instead.
static void hold_standard_descriptors() {
  for (int fd = 0; fd < 3; ++fd) {
    if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
    const int n = ::open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);
    if (n >= 0 && n != fd) {
      ::dup2(n, fd);
      ::close(n);
    }
  }
}

}  // namespace irnuc::cli

int main(int argc, char** argv) {
  using namespace irnuc::cli;
  hold_standard_descriptors();
  irnuc::remove_temporaries_on_signals();  // an interrupted run leaves no temporary behind
  irnuc::set_output_warning_handler(
      [](const std::string& m) { std::fprintf(stderr, "irnuc: warning: %s\n", m.c_str()); });
#ifdef IRNUC_HAVE_VIDEO
  irnuc::enable_video();
#endif
  CLI::App app{"irnuc: scene-based nonuniformity correction for infrared image sequences"};
  app.set_version_flag("--version", IRNUC_VERSION);
  app.require_subcommand(1);
  auto& r = registry();
  std::stable_sort(r.begin(), r.end(), [](auto& a, auto& b) { return a.first < b.first; });
  for (auto& [order, add] : r) add(app);
  // -q anywhere: before the subcommand or among its own flags.
  const auto be_quiet = [](std::int64_t) { irnuc::set_quiet(true); };
  app.add_flag_function("-q,--quiet", be_quiet,
                        "no progress line, summary or note on stderr (errors still are)");
  for (CLI::App* sub : app.get_subcommands({}))
    sub->add_flag_function("-q,--quiet", be_quiet,
                           "no progress line, summary or note on stderr (errors still are)")
        ->group("Output");
  if (argc < 2) {  // a bare `irnuc`: what it can do, not "a subcommand is required"
    app.name("irnuc");
    fmt::print("{}", app.help());
    return kExitUsage;
  }
  // `irnuc help [COMMAND]` is `irnuc [COMMAND] --help`.
  std::vector<char*> args(argv, argv + argc);
  static char help_flag[] = "--help";
  if (std::string(argv[1]) == "help") {
    args.erase(args.begin() + 1);
    args.insert(
        args.begin() + std::min<std::ptrdiff_t>(2, static_cast<std::ptrdiff_t>(args.size())),
        help_flag);
    argc = static_cast<int>(args.size());
    argv = args.data();
  }
  const std::string first = argv[1];
  const auto subs = app.get_subcommands({});
  const bool known = std::any_of(subs.begin(), subs.end(),
                                 [&](const CLI::App* c) { return c->check_name(first); });
  if (!first.empty() && first[0] != '-' && !known) {
    fmt::print(stderr, "{}\n", suggest_command(app, first));
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a subcommand's own exit status
  } catch (const CLI::CallForHelp& e) {
    prepare_help(app);  // e.g. only the chosen method's parameters
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  } catch (const CLI::ExtrasError& e) {
    const std::string hint = suggest_flag(app);
    if (hint.empty()) return app.exit(e) == 0 ? kExitOk : kExitUsage;
    fmt::print(stderr, "{}\n", hint);
    return kExitUsage;
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  } catch (const irnuc::InvalidArgument& e) {
    fmt::print(stderr, "irnuc: error: {}\n", e.what());
    return kExitUsage;
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "irnuc: error: {}\n", e.what());
    return kExitUsage;
  } catch (const irnuc::DataError& e) {
    fmt::print(stderr, "irnuc: error: {}\n", e.what());
    return kExitData;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "irnuc: error: out of memory (std::bad_alloc)\n");
    return kExitData;
  } catch (const std::exception& e) {
    fmt::print(stderr, "irnuc: error: {}\n", e.what());
    return kExitData;
  }
  return kExitOk;
}
