// SPDX-License-Identifier: Apache-2.0
// The memory budget: the machine's available memory, byte sizes, and the check of a run's need.
#include "irnuc/memory_budget.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "irnuc/error.hpp"

namespace irnuc {

namespace {

std::string file_text(const std::string& path) {
  std::ifstream f(path);
  if (!f) return {};
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// The value of "KEY <number>" in a /proc/meminfo or memory.stat text (times `unit`), or -1.
double keyed(const std::string& text, const std::string& key, double unit) {
  std::istringstream in(text);
  std::string k;
  double v = 0;
  while (in >> k >> v) {
    if (k == key || k == key + ":") return v * unit;
    in.ignore(1 << 20, '\n');
  }
  return -1;
}

// A cgroup's headroom: its limit minus what it uses that the kernel cannot drop (its inactive
// file cache can be); -1 when it sets no limit ("max", or v1's 2^63 - page).
double cgroup_headroom(const std::string& limit, const std::string& usage,
                       const std::string& stat) {
  if (limit.empty() || limit.rfind("max", 0) == 0) return -1;
  char* end = nullptr;
  const double lim = std::strtod(limit.c_str(), &end);
  if (end == limit.c_str() || !(lim > 0) || lim >= 0x1p60) return -1;
  const double used = usage.empty() ? 0 : std::strtod(usage.c_str(), nullptr);
  double cache = keyed(stat, "inactive_file", 1);
  if (cache < 0) cache = keyed(stat, "total_inactive_file", 1);
  return std::max(0.0, lim - std::max(0.0, used - std::max(0.0, cache)));
}

// The cgroup folders that may limit this process, its own first, then its ancestors.
std::vector<std::string> cgroup_dirs() {
  std::vector<std::string> dirs;
  std::istringstream in(file_text("/proc/self/cgroup"));
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string ctl = line.substr(a + 1, b - a - 1);
    std::string path = line.substr(b + 1);
    std::string root;
    if (ctl.empty())
      root = "/sys/fs/cgroup";  // v2 (unified)
    else if (ctl.find("memory") != std::string::npos)
      root = "/sys/fs/cgroup/memory";  // v1
    else
      continue;
    for (;;) {
      dirs.push_back(root + (path == "/" ? "" : path));
      if (path.empty() || path == "/") break;
      path = path.substr(0, std::max<std::size_t>(1, path.rfind('/')));
    }
  }
  return dirs;
}

}  // namespace

MachineMemory machine_memory_from(const std::string& meminfo, const std::string& cgroup_limit,
                                  const std::string& cgroup_usage, const std::string& cgroup_stat,
                                  const std::string& cgroup_name) {
  MachineMemory m;
  const double avail = keyed(meminfo, "MemAvailable", 1024);
  if (avail >= 0) {
    m.bytes = static_cast<std::uint64_t>(avail);
    m.source = "MemAvailable";
  }
  const double room = cgroup_headroom(cgroup_limit, cgroup_usage, cgroup_stat);
  if (room >= 0 && (m.source.empty() || room < static_cast<double>(m.bytes))) {
    m.bytes = static_cast<std::uint64_t>(room);
    m.source = "the headroom under the cgroup's " + cgroup_name;
  }
  return m;
}

MachineMemory machine_memory() {
  MachineMemory best = machine_memory_from(file_text("/proc/meminfo"), "", "", "", "");
  for (const std::string& d : cgroup_dirs()) {
    for (const auto& [limit, usage] :
         {std::pair{"memory.max", "memory.current"},
          std::pair{"memory.limit_in_bytes", "memory.usage_in_bytes"}}) {
      const std::string lim = file_text(d + "/" + limit);
      if (lim.empty()) continue;
      const MachineMemory c = machine_memory_from("", lim, file_text(d + "/" + usage),
                                                  file_text(d + "/memory.stat"), limit);
      if (!c.source.empty() && (best.source.empty() || c.bytes < best.bytes)) best = c;
    }
  }
  return best;
}

std::uint64_t default_memory_budget() { return machine_memory().bytes / 2; }

std::uint64_t parse_byte_size(const std::string& text) {
  std::string t;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) t += c;
  if (t == "auto") return 0;
  auto bad = [&] {
    return InvalidArgument("memory size '" + text +
                           "' is not a byte count such as 4G, 512M, 1.5GiB or auto");
  };
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || !std::isfinite(v) || v < 0 || t[0] == '-' || t[0] == '+') throw bad();
  std::string unit(end);
  for (char& c : unit) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (unit.size() > 1 && unit.back() == 'b') unit.pop_back();
  if (unit.size() > 1 && unit.back() == 'i') unit.pop_back();
  double scale = 1;
  if (unit == "k")
    scale = 0x1p10;
  else if (unit == "m")
    scale = 0x1p20;
  else if (unit == "g")
    scale = 0x1p30;
  else if (unit == "t")
    scale = 0x1p40;
  else if (!unit.empty() && unit != "b")
    throw bad();
  const double bytes = std::ceil(v * scale);
  if (bytes < 1 || bytes > 0x1p62) throw bad();
  return static_cast<std::uint64_t>(bytes);
}

std::string byte_size_text(double bytes) {
  char b[64];
  if (bytes < 1e3)
    std::snprintf(b, sizeof b, "%.0f bytes", bytes);
  else if (bytes < 1e6)
    std::snprintf(b, sizeof b, "%.0f kB", bytes / 1e3);
  else if (bytes < 1e7)
    std::snprintf(b, sizeof b, "%.1f MB", bytes / 1e6);
  else if (bytes < 1e9)
    std::snprintf(b, sizeof b, "%.0f MB", bytes / 1e6);
  else
    std::snprintf(b, sizeof b, "%.1f GB", bytes / 1e9);
  return b;
}

std::uint64_t MemoryNeed::total() const {
  std::uint64_t t = 0;
  for (const auto& p : parts) t += p.second;
  return t;
}

void check_memory_budget(const MemoryNeed& need, std::uint64_t max_memory, const std::string& path,
                         int width, int height) {
  std::string from = "as set";
  std::uint64_t budget = max_memory;
  if (budget == 0) {
    const MachineMemory m = machine_memory();
    if (m.source.empty()) return;  // the machine does not say: no default limit
    budget = m.bytes / 2;
    from = "the default, half of the " + byte_size_text(static_cast<double>(m.bytes)) +
           " available (" + m.source + ")";
  }
  const std::uint64_t total = need.total();
  if (total <= budget) return;
  std::vector<std::pair<std::string, std::uint64_t>> parts = need.parts;
  std::stable_sort(parts.begin(), parts.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string list;
  for (const auto& [what, bytes] : parts)
    if (bytes > 0)
      list += (list.empty() ? "" : ", ") + what + " " + byte_size_text(static_cast<double>(bytes));
  const std::string gib =
      std::to_string(static_cast<long long>(std::ceil(static_cast<double>(total) / 0x1p30))) + "G";
  throw DataError(std::to_string(width) + "x" + std::to_string(height) + " frames need " +
                      byte_size_text(static_cast<double>(total)) + " for this run (" + list +
                      "), above the memory budget of " +
                      byte_size_text(static_cast<double>(budget)) + " (" + from +
                      "): if the file is genuine, raise the budget with --max-memory " + gib +
                      " (Python: max_memory=\"" + gib + "\", GStreamer: max-memory=" + gib + ")",
                  {path});
}

std::uint64_t reader_buffer_bytes(const SequenceInfo& info) {
  const std::uint64_t n = static_cast<std::uint64_t>(info.width) * info.height;
  const std::uint64_t sample = pixel_size(info.type);
  // FFmpeg's decoder keeps its reference frames (YUV, up to 16 for H.264) and the gray frame it
  // converts to: 8 bytes a pixel measured for 8-bit H.264 (irnuc info of a 4096x4096 mp4).
  if (info.format.rfind("video", 0) == 0) return n * 10 * sample + (4u << 20);
  return n * sample + (1u << 20);
}

std::uint64_t writer_buffer_bytes(const std::string& path, int width, int height, PixelType type,
                                  const RawHints& hints) {
  const std::uint64_t n = static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
  const FileFormat* f = file_format(path, /*writing=*/true);
  if (f && f->name == "video") {
    // Measured over irnuc convert of 4096x4096 npy: libx264 34 bytes a pixel (its look-ahead
    // and reference frames), FFV1 130 (its per-slice contexts of 16-bit samples).
    return n * (hints.codec == "ffv1" ? 140 : 40) + (8u << 20);
  }
  // One conversion buffer of the output type and the display stretch's float frame.
  return n * (pixel_size(type) + 4) + (1u << 20);
}

}  // namespace irnuc
