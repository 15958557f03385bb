// SPDX-License-Identifier: Apache-2.0
// The .irnuc state file: a versioned header (magic, version, shape, frames, method and
// parameters as JSON), the state blocks and a CRC-32, written through a temporary + rename.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <climits>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "io_internal.hpp"
#include "irnuc/error.hpp"
#include "irnuc/io.hpp"

namespace irnuc {

using namespace io_detail;

namespace {

constexpr char kMagic[8] = {'I', 'R', 'N', 'U', 'C', 'S', 'T', '\n'};
constexpr std::uint32_t kVersion = 1;
// magic, version, width, height, frames, JSON length.
constexpr std::size_t kFixed = 8 + 4 + 4 + 4 + 8 + 4;
constexpr std::size_t kMaxJson = std::size_t{1} << 20;
// Frame counts are kept exactly in a double (JSON, Python) and can never overflow when counted on.
constexpr long long kMaxStateFrames = 1LL << 53;

// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), the checksum of zip and PNG.
std::uint32_t crc32(const unsigned char* p, std::size_t n, std::uint32_t crc = 0) noexcept {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

// The file is little-endian; the hosts irnuc builds on are too (checked at compile time).
static_assert(std::endian::native == std::endian::little,
              "state files assume a little-endian host");

template <class T>
void put(std::vector<unsigned char>& b, T v) {
  const auto* p = reinterpret_cast<const unsigned char*>(&v);
  b.insert(b.end(), p, p + sizeof(T));
}

template <class T>
T get(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

}  // namespace

void save_state_file(const std::string& path, const SavedState& s) {
  nlohmann::json j;
  j["method"] = s.method;
  j["params"] = nlohmann::json::object();
  for (const auto& [k, v] : s.params) j["params"][k] = v;
  j["blocks"] = nlohmann::json::array();
  for (const auto& p : s.planes)
    j["blocks"].push_back(
        {{"name", p.name}, {"type", p.is_f64 ? "f64" : "f32"}, {"count", p.size()}});
  const std::string text = j.dump();
  std::vector<unsigned char> head(kMagic, kMagic + 8);
  put<std::uint32_t>(head, kVersion);
  put<std::uint32_t>(head, static_cast<std::uint32_t>(s.width));
  put<std::uint32_t>(head, static_cast<std::uint32_t>(s.height));
  put<std::uint64_t>(head, static_cast<std::uint64_t>(s.frames));
  put<std::uint32_t>(head, static_cast<std::uint32_t>(text.size()));
  head.insert(head.end(), text.begin(), text.end());

  int fd = -1;
  TempPath tmp = TempPath::file(path, fd);
  std::FILE* f = ::fdopen(fd, "wb");
  if (!f) {
    const int e = errno;
    ::close(fd);
    throw_os(path, "cannot open temporary file", e);
  }
  try {
    std::uint32_t crc = crc32(head.data(), head.size());
    write_all(f, head.data(), head.size(), path, -1);
    for (const auto& p : s.planes) {
      const auto* bytes = p.is_f64 ? reinterpret_cast<const unsigned char*>(p.f64.data())
                                   : reinterpret_cast<const unsigned char*>(p.f32.data());
      const std::size_t n = p.size() * (p.is_f64 ? 8 : 4);
      crc = crc32(bytes, n, crc);
      write_all(f, bytes, n, path, -1);
    }
    write_all(f, &crc, 4, path, -1);
    close_and_commit(f, tmp, path);
  } catch (...) {
    close_and_discard(f, tmp);
    throw;
  }
}

bool is_state_file(const std::string& path) {
  // Only a regular file can be one, and only one is opened: opening a FIFO waits for a writer
  // that may never come. O_NONBLOCK and fstat cover a FIFO swapped in after the stat.
  if (!is_regular_file(path)) return false;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st {};
  char m[8];
  const bool yes = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && ::pread(fd, m, 8, 0) == 8 &&
                   std::memcmp(m, kMagic, 8) == 0;
  ::close(fd);
  return yes;
}

namespace {

// A real header is a few kilobytes (one method, its parameters, a few dozen blocks); these caps
// keep a crafted one from costing more than a few megabytes to parse.
constexpr std::size_t kMaxBlocks = 4096;
constexpr int kMaxJsonDepth = 4;

SavedState parse_state(const std::string& path, const unsigned char* d, std::uint64_t size) {
  auto fail = [&](const std::string& what) -> DataError { return DataError(what, {path}); };
  if (size < 8 || std::memcmp(d, kMagic, 8) != 0)
    throw fail("not an irnuc state file (no IRNUCST magic)");
  if (size < kFixed) throw fail("truncated state file: the header is cut short");
  const std::uint32_t version = get<std::uint32_t>(d + 8);
  if (version != kVersion)
    throw fail("state file version " + std::to_string(version) +
               " is not supported (this irnuc reads version " + std::to_string(kVersion) + ")");
  SavedState s;
  const std::uint32_t w = get<std::uint32_t>(d + 12), h = get<std::uint32_t>(d + 16);
  const std::uint64_t frames = get<std::uint64_t>(d + 20);
  const std::uint32_t jlen = get<std::uint32_t>(d + 28);
  if (!shape_ok(w, h))
    throw fail("state file has an invalid frame shape " + std::to_string(w) + "x" +
               std::to_string(h));
  if (frames > static_cast<std::uint64_t>(kMaxStateFrames))
    throw fail("state file has an invalid frame count " + std::to_string(frames) +
               " (at most 2^53)");
  if (jlen > kMaxJson)
    throw fail("state file header is implausibly long (" + std::to_string(jlen) +
               " bytes, at most " + std::to_string(kMaxJson) + ")");
  if (size < kFixed + jlen) throw fail("truncated state file: the header is cut short");
  nlohmann::json j;
  try {
    // Nesting beyond what the format uses is refused while parsing, before it costs memory.
    const nlohmann::json::parser_callback_t depth_cap =
        [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
          if (depth > kMaxJsonDepth)
            throw fail("state file header nests deeper than " + std::to_string(kMaxJsonDepth) +
                       " levels");
          return true;
        };
    j = nlohmann::json::parse(reinterpret_cast<const char*>(d + kFixed),
                              reinterpret_cast<const char*>(d + kFixed + jlen), depth_cap);
    s.method = j.at("method").get<std::string>();
    for (const auto& [k, v] : j.at("params").items()) s.params[k] = v.get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw fail(std::string("state file header is not valid: ") + e.what());
  }
  s.width = static_cast<int>(w);
  s.height = static_cast<int>(h);
  s.frames = static_cast<long long>(frames);
  // The sizes the blocks declare are summed and checked against the file before any block is
  // allocated: a small file cannot ask for more memory than it holds.
  const std::uint64_t body = size - kFixed - jlen;
  std::uint64_t need = 0;
  struct Decl {
    std::string name;
    bool f64;
    std::uint64_t count;
  };
  std::vector<Decl> decls;
  try {
    const auto& blocks = j.at("blocks");
    if (!blocks.is_array()) throw fail("state file header: 'blocks' is not a list");
    if (blocks.size() > kMaxBlocks)
      throw fail("state file declares " + std::to_string(blocks.size()) + " blocks (at most " +
                 std::to_string(kMaxBlocks) + ")");
    for (const auto& b : blocks) {
      Decl p;
      p.name = b.at("name").get<std::string>();
      const std::string type = b.at("type").get<std::string>();
      if (type != "f32" && type != "f64")
        throw fail("state block '" + p.name + "' has unknown type '" + type + "'");
      p.f64 = type == "f64";
      // Only a whole number is a count: a float (1e300, 2.5) or a negative one is refused here,
      // before a conversion that would be undefined or wrap.
      const auto& count = b.at("count");
      if (!count.is_number_unsigned())
        throw fail("state block '" + p.name + "' has count " + count.dump() +
                   ", not a whole number of values");
      p.count = count.get<std::uint64_t>();
      const std::uint64_t bytes_each = p.f64 ? 8 : 4;
      if (p.count > body / bytes_each || p.count * bytes_each > body - need)
        throw fail("truncated state file: block '" + p.name + "' declares " +
                   std::to_string(p.count) + " values, more than the " + std::to_string(size) +
                   "-byte file holds");
      need += p.count * bytes_each;
      decls.push_back(std::move(p));
    }
  } catch (const nlohmann::json::exception& e) {
    throw fail(std::string("state file header is not valid: ") + e.what());
  }
  need += kFixed + jlen + 4;
  if (size < need)
    throw fail("truncated state file: " + std::to_string(size) + " bytes, the header describes " +
               std::to_string(need));
  if (size > need)
    throw fail("state file has " + std::to_string(size - need) + " unexpected trailing bytes");
  const std::uint32_t stored = get<std::uint32_t>(d + need - 4);
  const std::uint32_t actual = crc32(d, need - 4);
  if (stored != actual) throw fail("state file checksum mismatch (CRC-32): the file is corrupt");
  std::uint64_t off = kFixed + jlen;
  for (auto& decl : decls) {
    StatePlane p;
    p.name = std::move(decl.name);
    p.is_f64 = decl.f64;
    const std::size_t n = decl.count * (p.is_f64 ? 8 : 4);
    if (p.is_f64)
      p.f64.resize(decl.count);
    else
      p.f32.resize(decl.count);
    if (n > 0) std::memcpy(p.is_f64 ? static_cast<void*>(p.f64.data()) : p.f32.data(), d + off, n);
    off += n;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double v = p.is_f64 ? p.f64[i] : p.f32[i];
      if (!std::isfinite(v))
        throw fail("state block '" + p.name + "' holds a non-finite value at index " +
                   std::to_string(i));
    }
    s.planes.push_back(std::move(p));
  }
  return s;
}

}  // namespace

StartFile load_start_file(const std::string& path) {
  StartFile f;
  // What is not a regular file cannot be a state: load_calibration says what it is (and never
  // opens a FIFO).
  if (!is_regular_file(path)) {
    f.calibration = load_calibration(path);
    return f;
  }
  auto map = std::make_unique<MappedFile>(path);
  if (map->size() < 8 || std::memcmp(map->data(), kMagic, 8) != 0) {
    f.calibration = io_detail::load_calibration(std::move(map), path);
    return f;
  }
  try {
    f.state = parse_state(path, map->data(), map->size());
  } catch (const std::bad_alloc&) {
    throw DataError(
        "not enough memory to load the state file (" + std::to_string(map->size()) + " bytes)",
        {path});
  }
  return f;
}

SavedState load_state_file(const std::string& path) {
  // stat, not open, decides: opening a FIFO with no writer would wait forever.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw_os(path, "cannot open", errno);
  if (!S_ISREG(st.st_mode))
    throw DataError("not a regular file (a state file is read whole)", {path});
  MappedFile map(path);
  try {
    return parse_state(path, map.data(), map.size());
  } catch (const std::bad_alloc&) {
    throw DataError(
        "not enough memory to load the state file (" + std::to_string(map.size()) + " bytes)",
        {path});
  }
}

}  // namespace irnuc
