// SPDX-License-Identifier: Apache-2.0
// The flags shared by the irnuc subcommands (see cli_options.hpp).
#include "cli_options.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "irnuc/error.hpp"
#include "irnuc/memory_budget.hpp"
#include "irnuc/number_text.hpp"
#include "irnuc/pipeline/run_request.hpp"

namespace irnuc::cli {

void RawOptions::add(CLI::App* cmd, const std::string& group) {
  cmd->add_option("--width", width, "raw frame width in pixels")
      ->check(CLI::Range(1, 1 << 20))
      ->group(group);
  cmd->add_option("--height", height, "raw frame height in pixels")
      ->check(CLI::Range(1, 1 << 20))
      ->group(group);
  cmd->add_option("--dtype", dtype, "raw sample type")
      ->check(CLI::IsMember({"u8", "u16", "f32"}))
      ->capture_default_str()
      ->group(group);
  cmd->add_option("--endian", endian, "raw byte order")
      ->check(CLI::IsMember({"little", "big"}))
      ->capture_default_str()
      ->group(group);
  // Checked as text before conversion: an unsigned option would take "-1" as 2^64 - 1.
  cmd->add_option("--file-header", file_header, "bytes to skip at the start of a raw file")
      ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{1} << 40))
      ->group(group);
  cmd->add_option("--frame-header", frame_header, "bytes to skip before each raw frame")
      ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{1} << 40))
      ->group(group);
  cmd->add_option("--max-pixels", max_pixels,
                  "largest frame (width x height) read from a compressed, tiled or streamed "
                  "input (PNG, TIFF, video, raw on stdin): a larger header is refused before "
                  "allocating")
      ->check(CLI::Range(std::int64_t{1}, std::int64_t{1} << 40))
      ->capture_default_str()
      ->group("Input");
  cmd->add_option("--max-memory", max_memory,
                  "memory budget of the run (e.g. 4G, 512M): a run whose reader, writer, "
                  "pipeline and method would need more for the input's frame size is refused "
                  "before its first frame (exit 2); auto: half the memory available (the "
                  "smaller of MemAvailable and the cgroup's limit)")
      ->type_name("SIZE")
      ->capture_default_str()
      ->group("Input");
  cmd->add_flag("--allow-gaps", allow_gaps,
                "read on past frames missing from a video (a step between two frames' "
                "timestamps above 1.5 frame durations, e.g. a damaged file the demuxer skipped "
                "over), with one warning giving their count and time; without it that is an "
                "error (exit 2)")
      ->group("Input");
}

RawHints RawOptions::hints() const {
  RawHints h;
  h.width = width;
  h.height = height;
  h.type = parse_pixel_type(dtype);
  h.big_endian = endian == "big";
  h.file_header = file_header;
  h.frame_header = frame_header;
  h.max_pixels = max_pixels;
  h.allow_gaps = allow_gaps;
  h.max_memory = max_memory.empty() ? 0 : parse_byte_size(max_memory);
  h.warn = [](const std::string& m) { std::fprintf(stderr, "irnuc: warning: %s\n", m.c_str()); };
  return h;
}

void FramesOption::add(CLI::App* cmd, const std::string& what, bool with_start) {
  cmd->add_option("--frames", text,
                  "frame range A:B: frames A..B-1, 0-based, B excluded, as a Python slice (A: to "
                  "the end, :B from the start); " +
                      what)
      ->type_name("A:B")
      ->check([](const std::string& t) {
        try {
          parse_frame_range(t);
        } catch (const std::exception& e) {
          return std::string(e.what());
        }
        return std::string();
      });
  if (with_start)
    cmd->add_flag("--start-at-range", start_at_range,
                  "start the filter at frame A instead: frames before A are not read into it "
                  "(default: the filter runs from frame 0 and learns from the frames before A, "
                  "which are not output)");
}

void EncodeOptions::add(CLI::App* cmd, const std::string& group) {
  cmd->add_option("--codec", codec,
                  "video codec for .mp4/.mkv output: h264 (default; 8-bit, libx264), mpeg4, or "
                  "ffv1 (lossless 8/16-bit gray, .mkv)")
      ->check(CLI::IsMember({"h264", "mpeg4", "ffv1"}))
      ->group(group);
  cmd->add_option("--display", display,
                  "display stretch of 8/16-bit video, PNG, PGM and TIFF output: auto (percentile "
                  "AGC: 0.5 %..99.5 % smoothed over ~30 frames), fixed:LO:HI (DN), or none "
                  "(default: auto for 8-bit video and PNG/PGM, none otherwise)")
      ->type_name("auto|fixed:LO:HI|none")
      ->group(group);
  cmd->add_option("--fps", fps,
                  "frame rate of .mp4/.mkv output, for inputs that state none (raw, npy, "
                  "images); default: a video input's own rate and time base, else 30")
      ->type_name("RATE")
      ->check([](const std::string& t) {
        try {
          parse_frame_rate(t);
        } catch (const std::exception& e) {
          return std::string(e.what());
        }
        return std::string();
      })
      ->group(group);
}

void EncodeOptions::apply(RawHints& hints) const {
  hints.codec = codec;
  if (!display.empty()) hints.display = parse_display(display);
  if (!fps.empty()) hints.frame_rate = parse_frame_rate(fps);
}

bool EncodeOptions::stretches() const { return !display.empty() && display != "none"; }

// CLI11 shows every flag as FLOAT (they all parse into a double): name the parameter's kind.
static const char* type_name(const ParamSpec& s) {
  switch (s.kind) {
    case ParamSpec::Kind::integer: return "INT";
    case ParamSpec::Kind::boolean: return "BOOL";
    case ParamSpec::Kind::real: break;
  }
  return "REAL";
}

std::string range_text(const ParamSpec& s) {
  std::string d = s.default_value ? format_number(*s.default_value) : "auto";
  if (s.kind == ParamSpec::Kind::boolean) return "default " + d + "; 0 = off, 1 = on";
  return "default " + d + ", range " + format_number(s.min) + ".." + format_number(s.max) +
         (s.odd ? ", odd" : "");
}

static std::vector<std::pair<CLI::App*, std::function<void()>>>& help_hooks() {
  static std::vector<std::pair<CLI::App*, std::function<void()>>> h;
  return h;
}

void on_help(CLI::App* cmd, std::function<void()> prepare) {
  help_hooks().emplace_back(cmd, std::move(prepare));
}

void prepare_help(CLI::App& app) {
  for (auto& [cmd, fn] : help_hooks())
    if (cmd->parsed()) fn();
}

void TableOptions::add(CLI::App* cmd, const std::vector<ParamSpec>& specs,
                       const std::string& group) {
  for (const auto& p : specs) {
    auto& v = values_[p.name];
    cmd->add_option("--" + p.name, v,
                    p.help + "\n  [" + range_text(p) +
                        (p.auto_rule.empty() ? "" : "; auto: " + p.auto_rule) + "]")
        ->type_name(type_name(p))
        ->group(group);
  }
}

ParamMap TableOptions::given() const {
  ParamMap m;
  for (const auto& [name, v] : values_)
    if (v) m[name] = *v;
  return m;
}

void MethodOptions::add(CLI::App* cmd, std::function<std::vector<std::string>()> selected) {
  cmd_ = cmd;
  for (const auto& m : methods()) {
    for (const auto& p : m.params) {
      auto it = owners_.find(p.name);
      if (it != owners_.end()) {
        it->second += "," + m.name;
        continue;
      }
      owners_[p.name] = m.name;
      values_[p.name] = std::nullopt;
    }
  }
  // Help lists each method's own default and range, from the same tables.
  for (auto& [name, owners] : owners_) {
    std::string help;
    const ParamSpec* first = nullptr;
    for (const auto& m : methods())
      for (const auto& p : m.params)
        if (p.name == name) {
          if (!first) first = &p;
          if (help.empty()) help = p.help;
          help += "\n  [" + m.name + ": " + range_text(p) +
                  (p.auto_rule.empty() ? "" : "; auto: " + p.auto_rule) + "]";
        }
    flags_[name] = cmd->add_option("--" + name, values_[name], help)
                       ->type_name(type_name(*first))
                       ->group("Method parameters");
  }
  on_help(cmd, [this, selected] { prepare_help(selected()); });
}

void MethodOptions::prepare_help(const std::vector<std::string>& chosen) {
  std::vector<const MethodInfo*> ms;
  for (const auto& n : chosen) {
    const auto& all = methods();
    auto it =
        std::find_if(all.begin(), all.end(), [&](const MethodInfo& m) { return m.name == n; });
    if (it != all.end()) ms.push_back(&*it);
  }
  for (auto& [name, opt] : flags_) {
    std::string help, type;
    for (const MethodInfo* m : ms)
      for (const auto& p : m->params)
        if (p.name == name) {
          if (help.empty()) help = p.help;
          if (type.empty()) type = type_name(p);
          help += "\n  [" + (ms.size() > 1 ? m->name + ": " : std::string()) + range_text(p) +
                  (p.auto_rule.empty() ? "" : "; auto: " + p.auto_rule) + "]";
        }
    if (help.empty()) {
      opt->group("");  // hidden from help; still accepted (and checked after parsing)
      continue;
    }
    std::string group = "Parameters of ";
    for (std::size_t i = 0; i < ms.size(); ++i) group += (i ? ", " : "") + ms[i]->name;
    opt->description(help)->type_name(type)->group(group);
  }
  const bool list = cmd_->get_option_no_throw("--methods") != nullptr;  // compare
  const std::string cmd = "irnuc " + cmd_->get_name() + (list ? " --methods" : " --method");
  if (ms.empty())
    cmd_->footer("Method parameters: `" + cmd + " NAME" + (list ? "[,NAME...]" : "") +
                 " --help` lists NAME's (typed, with defaults and ranges), e.g. `" + cmd +
                 " lms --help`; `irnuc methods` lists the methods and `irnuc methods NAME` a "
                 "method's table.");
  else if (cmd_->count(list ? "--methods" : "--method") == 0)
    cmd_->footer("The parameters listed are those of the default method, " + ms[0]->name + "; `" +
                 cmd +
                 " NAME --help` lists another method's, `irnuc methods` lists "
                 "the methods.");
  else
    cmd_->footer("Only the parameters of the method" + std::string(ms.size() > 1 ? "s" : "") +
                 " chosen are listed; `irnuc methods` lists the others.");
}

ParamMap MethodOptions::given() const {
  ParamMap out;
  for (const auto& [name, v] : values_)
    if (v) out[name] = *v;
  return out;
}

ParamMap MethodOptions::params(const std::string& method_name) const {
  RunRequest r;
  r.method = method_name;
  r.method_given = true;
  r.params = given();
  return resolve_run(r).params;
}

ParamMap MethodOptions::params_among(const std::string& method_name,
                                     const std::vector<std::string>& all) const {
  ParamMap out;
  for (const auto& [name, v] : values_) {
    if (!v) continue;
    std::vector<std::string> takers;
    bool shared = false;
    for (const auto& other : all)
      for (const auto& p : method(other).params)
        if (p.name == name) {
          takers.push_back(other);
          shared = p.shared;
        }
    if (takers.empty())
      throw InvalidArgument("--" + name +
                            " does not apply to any of the methods compared (it is a " +
                            owners_.at(name) + " parameter)");
    if (takers.size() > 1 && !shared)
      throw InvalidArgument("--" + name + " would apply to " + std::to_string(takers.size()) +
                            " methods with a different meaning for each: give it per method, "
                            "e.g. --methods " +
                            takers[0] + ":" + name + "=" + format_number(*v) + "," + takers[1]);
    if (std::find(takers.begin(), takers.end(), method_name) != takers.end()) out[name] = *v;
  }
  return out;
}

ScopedMethod parse_scoped_method(const std::string& item) {
  ScopedMethod s;
  std::size_t colon = item.find(':');
  s.name = item.substr(0, colon);
  const MethodInfo& m = method(s.name);
  while (colon != std::string::npos) {
    const std::size_t next = item.find(':', colon + 1);
    const std::string kv =
        item.substr(colon + 1, next == std::string::npos ? next : next - colon - 1);
    const std::size_t eq = kv.find('=');
    double v = 0;
    std::size_t used = 0;
    bool ok = eq != std::string::npos && eq > 0 && eq + 1 < kv.size();
    if (ok) {
      try {
        v = std::stod(kv.substr(eq + 1), &used);
      } catch (const std::exception&) {
        ok = false;
      }
      ok = ok && used == kv.size() - eq - 1;
    }
    if (!ok)
      throw InvalidArgument("'" + item + "': expected METHOD:PARAM=VALUE[:PARAM=VALUE...], got '" +
                            kv + "'");
    s.params[kv.substr(0, eq)] = v;
    colon = next;
  }
  m.resolve(s.params);
  return s;
}

std::string default_method_list(bool with_calibration) {
  std::string list;
  for (const auto& m : methods())
    if (with_calibration || !m.needs_calibration) list += (list.empty() ? "" : ",") + m.name;
  return list;
}

std::string methods_help() {
  std::string s = "NUC method:";
  for (const auto& m : methods()) s += "\n  " + m.name + ": " + m.summary;
  return s;
}

std::pair<int, int> parse_size(const std::string& s) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  std::istringstream in(s);
  if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> extra) || w < 1 || h < 1)
    throw InvalidArgument("size '" + s + "' is not WIDTHxHEIGHT (e.g. 640x512)");
  return {w, h};
}

}  // namespace irnuc::cli
