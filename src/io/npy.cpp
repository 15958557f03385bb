// SPDX-License-Identifier: Apache-2.0
// NumPy .npy sequences (and calibration files): header parsing, memory-mapped reading, writing
// with a reserved header whose frame count is patched at commit.
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "io_internal.hpp"

namespace irnuc::io_detail {

namespace {

// The header is a Python dict literal such as
//   {'descr': '<u2', 'fortran_order': False, 'shape': (3, 7, 13), }
// Only strings, True/False, integers and tuples of integers can appear in valid files.
class DictParser {
 public:
  DictParser(std::string text, std::string path) : s_(std::move(text)), path_(std::move(path)) {}

  NpyHeader parse() {
    NpyHeader h;
    bool have_descr = false, have_order = false, have_shape = false;
    std::string descr;
    bool fortran = false;
    ws();
    expect('{');
    for (;;) {
      ws();
      if (peek() == '}') break;
      const std::string key = string_lit();
      ws();
      expect(':');
      ws();
      if (key == "descr") {
        if (peek() != '\'' && peek() != '"')
          fail("'descr' is not a simple dtype string (structured arrays are not supported)");
        descr = string_lit();
        have_descr = true;
      } else if (key == "fortran_order") {
        fortran = boolean();
        have_order = true;
      } else if (key == "shape") {
        h.shape = tuple();
        have_shape = true;
      } else {
        fail("unexpected key '" + key + "'");
      }
      ws();
      if (peek() == ',') {
        ++i_;
        continue;
      }
      ws();
      if (peek() != '}') fail("expected ',' or '}'");
    }
    if (!have_descr || !have_order || !have_shape)
      fail("missing 'descr', 'fortran_order' or 'shape'");
    if (fortran)
      throw DataError(
          "fortran_order arrays are not supported: save a C-order array "
          "(numpy.ascontiguousarray)",
          {path_});
    set_dtype(h, descr);
    return h;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const {
    std::string shown = s_.substr(0, 160);
    while (!shown.empty() && (shown.back() == ' ' || shown.back() == '\n')) shown.pop_back();
    throw DataError("corrupt npy header: " + why + " in \"" + shown + "\"", {path_});
  }
  char peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r'))
      ++i_;
  }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++i_;
  }
  std::string string_lit() {
    const char q = peek();
    if (q != '\'' && q != '"') fail("expected a quoted string");
    const std::size_t start = ++i_;
    while (i_ < s_.size() && s_[i_] != q) {
      if (s_[i_] == '\\') fail("escapes are not expected");
      ++i_;
    }
    if (i_ >= s_.size()) fail("unterminated string");
    return s_.substr(start, i_++ - start);
  }
  bool boolean() {
    if (s_.compare(i_, 4, "True") == 0) return i_ += 4, true;
    if (s_.compare(i_, 5, "False") == 0) return i_ += 5, false;
    fail("expected True or False");
  }
  std::int64_t integer() {
    if (peek() < '0' || peek() > '9') fail("expected a non-negative integer");
    std::int64_t v = 0;
    while (peek() >= '0' && peek() <= '9') {
      if (v > (std::int64_t{1} << 50)) fail("dimension too large");
      v = v * 10 + (s_[i_++] - '0');
    }
    if (peek() == 'L') ++i_;  // Python 2 longs
    return v;
  }
  std::vector<std::int64_t> tuple() {
    std::vector<std::int64_t> dims;
    expect('(');
    for (;;) {
      ws();
      if (peek() == ')') break;
      dims.push_back(integer());
      ws();
      if (peek() == ',')
        ++i_;
      else if (peek() != ')')
        fail("expected ',' or ')' in shape");
    }
    ++i_;
    return dims;
  }
  void set_dtype(NpyHeader& h, const std::string& d) const {
    const char order = d.size() == 3 ? d[0] : (d.size() == 2 ? '=' : '?');
    const std::string code = d.size() >= 2 ? d.substr(d.size() - 2) : d;
    const bool known_order = order == '<' || order == '>' || order == '=' || order == '|';
    const bool native_big = !kLittleHost;
    if (known_order && (code == "u1" || code == "b1")) {  // bool masks: bytes 0 or 1
      h.type = PixelType::u8;
    } else if (known_order && order != '|' && (code == "u2" || code == "f4")) {
      h.type = code == "u2" ? PixelType::u16 : PixelType::f32;
      h.big_endian = order == '>' || (order == '=' && native_big);
    } else {
      throw DataError(
          "unsupported dtype '" + d +
              "': irnuc reads uint8 ('|u1'), bool ('|b1'), uint16 ('<u2', '>u2') and float32 "
              "('<f4', '>f4')",
          {path_});
    }
  }

  std::string s_;
  std::string path_;
  std::size_t i_ = 0;
};

std::string dtype_str(PixelType t, bool big_endian) {
  switch (t) {
    case PixelType::u8: return "|u1";
    case PixelType::u16: return big_endian ? ">u2" : "<u2";
    case PixelType::f32: return big_endian ? ">f4" : "<f4";
  }
  return "?";
}

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

std::string dict_text(PixelType t, bool be, const std::string& shape) {
  return "{'descr': '" + dtype_str(t, be) + "', 'fortran_order': False, 'shape': " + shape + ", }";
}

std::size_t round64(std::size_t n) { return (n + 63) / 64 * 64; }

/// A mapped npy file with its header parsed and its data size checked.
struct OpenedNpy {
  std::unique_ptr<MappedFile> map;
  NpyHeader hdr;
  std::int64_t frames = 0;
  int width = 0, height = 0;
};

// The npy file `map` of `path`, its header parsed and its data size checked.
OpenedNpy checked_npy(std::unique_ptr<MappedFile> map, const std::string& path, bool calibration) {
  OpenedNpy o;
  o.map = std::move(map);
  o.hdr = parse_npy_header(o.map->data(), o.map->size(), path);
  const auto& s = o.hdr.shape;
  if (calibration) {
    if (o.hdr.type != PixelType::f32 || s.size() != 3 || s[0] != 2)
      throw DataError(
          "not a calibration file: expected float32 of shape (2, height, width) "
          "(gain, offset), found " +
              std::string(pixel_type_name(o.hdr.type)) + " of shape " + shape_text(s),
          {path});
  } else if (s.size() != 2 && s.size() != 3) {
    throw DataError("shape " + shape_text(s) + " is not (frames, height, width) or (height, width)",
                    {path});
  }
  o.frames = s.size() == 3 ? s[0] : 1;
  const std::int64_t h = s[s.size() - 2], w = s[s.size() - 1];
  if (!shape_ok(w, h))
    throw DataError("unsupported frame shape " + std::to_string(w) + "x" + std::to_string(h) +
                        " (shape " + shape_text(s) + ")",
                    {path});
  o.width = static_cast<int>(w);
  o.height = static_cast<int>(h);
  const std::uint64_t fb = static_cast<std::uint64_t>(w) * h * pixel_size(o.hdr.type);
  const std::uint64_t avail = o.map->size() - o.hdr.data_offset;
  if (fb > 0 && avail / fb < static_cast<std::uint64_t>(o.frames)) {
    const auto k = static_cast<std::int64_t>(avail / fb);
    throw DataError("truncated: expected " + std::to_string(fb) + " bytes, got " +
                        std::to_string(avail - static_cast<std::uint64_t>(k) * fb) +
                        " (header says shape " + shape_text(s) + " " + pixel_type_name(o.hdr.type) +
                        ", file has " + std::to_string(avail) + " data bytes)",
                    {path, k});
  }
  return o;
}

OpenedNpy open_checked(const std::string& path, bool calibration) {
  if (!is_regular_file(path)) {
    if (::access(path.c_str(), F_OK) != 0) throw_os(path, "cannot open", errno);
    throw DataError("not a regular file (npy files are memory-mapped)", {path});
  }
  return checked_npy(std::make_unique<MappedFile>(path), path, calibration);
}

class NpyWriter final : public WriterBase {
 public:
  NpyWriter(const std::string& path, int w, int h, PixelType t, bool big_endian)
      : WriterBase(path, w, h, t, big_endian), tmp_(TempPath::file(path, fd_)) {
    f_ = ::fdopen(fd_, "wb");
    if (!f_) {
      const int e = errno;
      ::close(fd_);
      throw_os(path, "cannot open temporary file", e);
    }
    header_size_ = npy_reserved_header(t, big_endian, h, w);
    const std::string hdr = make_npy_header(t, big_endian, {0, h, w}, header_size_);
    write_all(f_, hdr.data(), hdr.size(), path_, -1);
  }
  ~NpyWriter() override {
    if (!committed_) abandon();
  }

 protected:
  void put_frame(const unsigned char* bytes, std::int64_t index) override {
    write_all(f_, bytes, static_cast<std::size_t>(width_) * height_ * pixel_size(type_), path_,
              index);
  }
  void finish(std::int64_t frames) override {
    const std::string hdr =
        make_npy_header(type_, big_endian_, {frames, height_, width_}, header_size_);
    if (std::fflush(f_) != 0 || std::fseek(f_, 0, SEEK_SET) != 0)
      throw_os(path_, "write failed", errno);
    write_all(f_, hdr.data(), hdr.size(), path_, -1);
    close_and_commit(f_, tmp_, path_);
  }
  void abandon() noexcept override { close_and_discard(f_, tmp_); }

 private:
  int fd_ = -1;
  TempPath tmp_;
  std::FILE* f_ = nullptr;
  std::size_t header_size_ = 0;
};

}  // namespace

NpyHeader parse_npy_header(const unsigned char* data, std::uint64_t size, const std::string& path) {
  if (size < 10 || std::memcmp(data, "\x93NUMPY", 6) != 0)
    throw DataError("not an npy file (bad magic; expected \\x93NUMPY)", {path});
  const int major = data[6], minor = data[7];
  std::uint64_t len = 0, start = 0;
  if (major == 1) {
    len = data[8] | (std::uint64_t{data[9]} << 8);
    start = 10;
  } else if (major == 2 || major == 3) {
    if (size < 12) throw DataError("truncated npy header", {path});
    len = data[8] | (std::uint64_t{data[9]} << 8) | (std::uint64_t{data[10]} << 16) |
          (std::uint64_t{data[11]} << 24);
    start = 12;
  } else {
    throw DataError(
        "unsupported npy version " + std::to_string(major) + "." + std::to_string(minor), {path});
  }
  if (start + len > size)
    throw DataError("truncated npy header: expected " + std::to_string(start + len) +
                        " bytes, got " + std::to_string(size),
                    {path});
  NpyHeader h =
      DictParser(std::string(reinterpret_cast<const char*>(data + start), len), path).parse();
  h.data_offset = start + len;
  return h;
}

std::string make_npy_header(PixelType t, bool big_endian, const std::vector<std::int64_t>& shape,
                            std::size_t total) {
  const std::string dict = dict_text(t, big_endian, shape_text(shape));
  const std::size_t need = 10 + dict.size() + 1;
  if (total == 0) total = round64(need);
  if (total < need || total - 10 > 0xffff)
    throw InvalidArgument("npy header does not fit its reserved space");
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  const std::size_t len = total - 10;
  out += static_cast<char>(len & 0xff);
  out += static_cast<char>(len >> 8);
  out += dict;
  out.append(total - need, ' ');
  out += '\n';
  return out;
}

std::size_t npy_reserved_header(PixelType t, bool big_endian, int h, int w) {
  const std::string widest =
      "(99999999999999999999, " + std::to_string(h) + ", " + std::to_string(w) + ")";
  return round64(10 + dict_text(t, big_endian, widest).size() + 1);
}

std::unique_ptr<SequenceReader> open_npy(const std::string& path) {
  OpenedNpy o = open_checked(path, false);
  SequenceInfo info{o.width, o.height, o.hdr.type, o.frames, "npy"};
  const std::uint64_t fb = static_cast<std::uint64_t>(o.width) * o.height * pixel_size(o.hdr.type);
  return make_mapped_reader(std::move(o.map), std::move(info), o.hdr.data_offset, fb,
                            o.hdr.big_endian);
}

std::unique_ptr<SequenceWriter> create_npy(const std::string& path, int w, int h, PixelType t,
                                           bool big_endian) {
  return std::make_unique<NpyWriter>(path, w, h, t, big_endian);
}

}  // namespace irnuc::io_detail

namespace irnuc {

using namespace io_detail;

void save_calibration(const std::string& path, const Calibration& cal) {
  const int w = cal.gain.width(), h = cal.gain.height();
  if (!shape_ok(w, h) || cal.offset.width() != w || cal.offset.height() != h)
    throw InvalidArgument("calibration planes must be non-empty and of one shape: gain is " +
                              std::to_string(w) + "x" + std::to_string(h) + ", offset is " +
                              std::to_string(cal.offset.width()) + "x" +
                              std::to_string(cal.offset.height()),
                          {path});
  NpyWriter out(path, w, h, PixelType::f32, false);
  out.write(cal.gain.view());
  out.write(cal.offset.view());
  out.commit();
}

Calibration load_calibration(const std::string& path) {
  if (!is_regular_file(path)) {
    if (::access(path.c_str(), F_OK) != 0) throw_os(path, "cannot open", errno);
    throw DataError("not a regular file (npy files are memory-mapped)", {path});
  }
  return io_detail::load_calibration(std::make_unique<MappedFile>(path), path);
}

}  // namespace irnuc

namespace irnuc::io_detail {

Calibration load_calibration(std::unique_ptr<MappedFile> map, const std::string& path) {
  OpenedNpy o = checked_npy(std::move(map), path, true);
  Calibration cal{Frame<float>(o.width, o.height), Frame<float>(o.width, o.height)};
  const std::size_t n = cal.gain.pixels();
  const unsigned char* p = o.map->data() + o.hdr.data_offset;
  const bool swap = o.hdr.big_endian == kLittleHost;
  copy_samples(p, cal.gain.data(), n, 4, swap);
  copy_samples(p + n * 4, cal.offset.data(), n, 4, swap);
  // A NaN or infinite coefficient would spread into every corrected frame: refuse the file.
  for (const Frame<float>* plane : {&cal.gain, &cal.offset}) {
    const float* v = plane->data();
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(v[i]))
        throw DataError(std::string("the ") + (plane == &cal.gain ? "gain" : "offset") +
                            " plane holds " + (std::isnan(v[i]) ? "NaN" : "an infinity") +
                            " at pixel (" + std::to_string(i % o.width) + ", " +
                            std::to_string(i / o.width) +
                            "): a calibration must be finite everywhere",
                        {path});
  }
  check_calibration(cal, path);
  return cal;
}

}  // namespace irnuc::io_detail
