// SPDX-License-Identifier: Apache-2.0
// The flags shared by the irnuc subcommands: raw-input hints, frame ranges, output encoding, and
// method parameters from the registry's tables.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "irnuc/corrector.hpp"
#include "irnuc/frame_range.hpp"
#include "irnuc/io.hpp"
#include "job_output.hpp"

namespace irnuc::cli {

/// --width --height --dtype --endian --file-header --frame-header, for raw files and "-"; and
/// for every reader --max-pixels, the frame-size ceiling, --max-memory, the run's memory budget,
/// and --allow-gaps (video).
struct RawOptions {
  int width = 0, height = 0;
  std::string dtype = "u16", endian = "little";
  std::uint64_t file_header = 0, frame_header = 0;
  std::int64_t max_pixels = kDefaultMaxPixels;  ///< --max-pixels (RawHints::max_pixels)
  bool allow_gaps = false;                      ///< --allow-gaps (RawHints::allow_gaps)
  std::string max_memory = "auto";              ///< --max-memory (RawHints::max_memory)
  /// The hints; their warn prints "irnuc: warning: ..." on stderr (also with --quiet).
  void add(CLI::App* cmd, const std::string& group = "Raw input");
  RawHints hints() const;
};

/// --frames A:B, the one frame range of every command that reads a sequence, and for the
/// commands that run a method --start-at-range.
struct FramesOption {
  std::string text;
  bool start_at_range = false;
  /// `what` says what the range selects for this command (appended to the flag's help).
  void add(CLI::App* cmd, const std::string& what, bool with_start = false);
  /// The parsed range (InvalidArgument for a malformed one).
  FrameRange range() const { return parse_frame_range(text); }
};

/// --codec, --display and --fps, for writing video and 8/16-bit images.
struct EncodeOptions {
  std::string codec, display, fps;
  void add(CLI::App* cmd, const std::string& group = "Output encoding");
  /// Sets hints.codec, hints.display and hints.frame_rate (InvalidArgument for a malformed
  /// --display or --fps).
  void apply(RawHints& hints) const;
  /// True when --display asks for a stretch (auto or fixed).
  bool stretches() const;
};

/// One --NAME flag for every parameter of every registered method (help from the parameter
/// tables); after parsing, `params(method)` gives the ones the user set, checked to belong.
class MethodOptions {
 public:
  /// `selected` names the methods the command line chose (read when --help is asked for, after
  /// parsing): help then lists only their parameters, typed, with their ranges; with none, it
  /// lists no parameter and says how to see a method's.
  void add(CLI::App* cmd, std::function<std::vector<std::string>()> selected);
  /// The flags given on the command line, validated for `method`: a flag the method does not
  /// take, or that its configuration ignores, is a usage error (InvalidArgument).
  ParamMap params(const std::string& method) const;
  /// Every flag given on the command line, whichever methods take it (for a RunRequest).
  ParamMap given() const;
  /// For one of several methods run on the same sequence (compare): the flags given that
  /// `method` takes. A flag that no method of `all` takes, or (unless it is a shared parameter
  /// such as threads) that more than one of them takes, is a usage error: it would mean
  /// different things to each.
  ParamMap params_among(const std::string& method, const std::vector<std::string>& all) const;

 private:
  void prepare_help(const std::vector<std::string>& chosen);

  CLI::App* cmd_ = nullptr;
  std::map<std::string, std::optional<double>> values_;
  std::map<std::string, std::string> owners_;  // flag → methods taking it
  std::map<std::string, CLI::Option*> flags_;
};

/// Called before help is printed for `cmd` (e.g. to narrow the method parameters shown).
void on_help(CLI::App* cmd, std::function<void()> prepare);
/// Runs the on_help hooks of the subcommands that were parsed.
void prepare_help(CLI::App& app);

/// One --NAME flag per parameter of a table (help, default and range from it); after parsing,
/// given() holds the ones the user set.
class TableOptions {
 public:
  void add(CLI::App* cmd, const std::vector<ParamSpec>& specs, const std::string& group);
  ParamMap given() const;

 private:
  std::map<std::string, std::optional<double>> values_;
};

/// "default D, range LO..HI[, odd]" or "auto: RULE; range ..." for a parameter's flag help.
std::string range_text(const ParamSpec& s);

/// Help text for `--method`: each method with its summary.
std::string methods_help();

/// One entry of a methods list: "NAME" or "NAME:PARAM=VALUE[:PARAM=VALUE...]" (compare's
/// --methods), parameters validated for the method. InvalidArgument otherwise.
struct ScopedMethod {
  std::string name;
  ParamMap params;
};
ScopedMethod parse_scoped_method(const std::string& item);

/// Every registered method that can run on a sequence alone (no calibration), or all of them
/// when a calibration is given, comma-separated in registry order.
std::string default_method_list(bool with_calibration);

/// "WxH" → (w, h); InvalidArgument otherwise.
std::pair<int, int> parse_size(const std::string& s);

}  // namespace irnuc::cli
