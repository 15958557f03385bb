// SPDX-License-Identifier: Apache-2.0
// irnuc.read/write/open, still images and calibration files over the C++ io library.
#include "irnuc/io.hpp"

#include <cstring>
#include <mutex>
#include <vector>

#include "bindings.hpp"
#include "irnuc/error.hpp"
#include "irnuc/two_point.hpp"
#include "numpy_frames.hpp"

namespace irnuc::python {

namespace {

// Copies a reader's contiguous frame into row-contiguous destination memory.
void copy_frame(const AnyConstView& v, char* dst) {
  const std::size_t row = pixel_size(v.type) * static_cast<std::size_t>(v.width);
  const char* src = static_cast<const char*>(v.data);
  const std::size_t stride = pixel_size(v.type) * static_cast<std::size_t>(v.stride);
  for (int y = 0; y < v.height; ++y) std::memcpy(dst + y * row, src + y * stride, row);
}

std::size_t frame_bytes(const SequenceInfo& i) {
  return pixel_size(i.type) * static_cast<std::size_t>(i.width) *
         static_cast<std::size_t>(i.height);
}

// Reads up to `count` (< 0: all) frames of an open reader into a new (k, h, w) array.
py::array read_frames(SequenceReader& r, long long count) {
  const SequenceInfo info = r.info();
  const std::size_t fb = frame_bytes(info);
  auto shape = [&](py::ssize_t n) { return std::vector<py::ssize_t>{n, info.height, info.width}; };
  long long known = -1;
  if (info.frames >= 0) {
    known = std::max<long long>(0, info.frames - r.index());
    if (count >= 0) known = std::min(known, count);
  }
  if (known >= 0) {
    // The frame count is known: read straight into the result, no intermediate copy.
    py::array out(dtype_of(info.type), shape(static_cast<py::ssize_t>(known)));
    char* d = static_cast<char*>(out.mutable_data());
    long long got = 0;
    {
      py::gil_scoped_release nogil;
      AnyConstView v;
      while (got < known && r.next(v)) copy_frame(v, d + static_cast<std::size_t>(got++) * fb);
    }
    if (got < known)
      throw DataError("the sequence ended after " + std::to_string(got) + " of " +
                      std::to_string(known) + " frames");
    return out;
  }
  std::vector<char> buf;  // streams: length unknown until the end
  long long got = 0;
  {
    py::gil_scoped_release nogil;
    AnyConstView v;
    while ((count < 0 || got < count) && r.next(v)) {
      buf.resize(buf.size() + fb);
      copy_frame(v, buf.data() + static_cast<std::size_t>(got++) * fb);
    }
  }
  py::array out(dtype_of(info.type), shape(static_cast<py::ssize_t>(got)));
  if (got) std::memcpy(out.mutable_data(), buf.data(), buf.size());
  return out;
}

void skip(SequenceReader& r, long long n) {
  py::gil_scoped_release nogil;
  AnyConstView v;
  for (long long i = 0; i < n && r.next(v); ++i) {
  }
}

/// irnuc.open(): a sequence read frame by frame, memory bounded by one frame.
class PyReader {
 public:
  PyReader(const std::string& path, const RawHints& h) : path_(path), r_(open_sequence(path, h)) {}
  // Every method takes mu_ through lock(): the GIL is released while waiting for the mutex
  // (a thread holding mu_ may be waiting for the GIL), then taken back with mu_ held.
  SequenceInfo info() const {
    auto l = lock();
    check();
    return r_->info();
  }
  py::object next() {
    auto l = lock();
    check();
    const SequenceInfo& i = r_->info();
    py::array out(dtype_of(i.type), std::vector<py::ssize_t>{i.height, i.width});
    bool ok;
    {
      py::gil_scoped_release nogil;
      AnyConstView v;
      ok = r_->next(v);
      if (ok) copy_frame(v, static_cast<char*>(out.mutable_data()));
    }
    if (!ok) throw py::stop_iteration();
    return out;
  }
  py::array read(py::object count) {
    const long long n = count.is_none() ? -1 : count.cast<long long>();
    auto l = lock();
    check();
    return read_frames(*r_, n);
  }
  long long index() const {
    auto l = lock();
    check();
    return r_->index();
  }
  void close() {
    std::unique_ptr<SequenceReader> gone;
    {
      auto l = lock();
      gone = std::move(r_);
    }
    py::gil_scoped_release nogil;  // closing may flush or join decoder threads
    gone.reset();
  }
  const std::string& path() const { return path_; }

 private:
  std::unique_lock<std::mutex> lock() const {
    py::gil_scoped_release nogil;
    return std::unique_lock<std::mutex>(mu_);
  }
  void check() const {
    if (!r_) throw py::value_error("I/O operation on a closed irnuc reader (" + path_ + ")");
  }
  std::string path_;
  std::unique_ptr<SequenceReader> r_;
  mutable std::mutex mu_;
};

py::array read(py::handle path, long long start, py::object count, const py::kwargs& kw) {
  const RawHints h = hints_from(kw, "read");
  if (start < 0) throw py::value_error("read: start must be >= 0");
  if (!count.is_none() && count.cast<long long>() < 0)
    throw py::value_error("read: count must be >= 0");
  auto r = open_sequence(path_str(path), h);
  skip(*r, start);
  return read_frames(*r, count.is_none() ? -1 : count.cast<long long>());
}

void write(py::handle path, py::object frames, py::handle dtype, py::object codec,
           py::object display, py::object fps, const py::kwargs& kw) {
  RawHints h = hints_from(kw, "write");
  if (!fps.is_none()) h.frame_rate = parse_frame_rate(py::str(fps).cast<std::string>());
  if (!codec.is_none()) h.codec = codec.cast<std::string>();
  if (!display.is_none()) h.display = parse_display(display.cast<std::string>());
  // Other real types (float64, int32, bool...) become float32 first (FrameStack), then the
  // file's type by the writer (rounded and clamped for integers).
  FrameStack s(frames, "frames", true, true);
  const bool stretch =
      h.display.mode == DisplayStretch::Mode::agc || h.display.mode == DisplayStretch::Mode::fixed;
  // A display stretch needs integer samples: float frames then default to u16.
  const PixelType t = !dtype.is_none()                        ? parse_dtype(dtype)
                      : stretch && s.type() == PixelType::f32 ? PixelType::u16
                                                              : s.type();
  auto w = create_sequence(path_str(path), s.width(), s.height(), t, h);
  py::gil_scoped_release nogil;
  for (std::int64_t i = 0; i < s.count(); ++i) w->write(s.frame(i));
  w->commit();
}

}  // namespace

void bind_io(py::module_& m) {
  py::class_<PyReader>(m, "Reader", R"doc(
A sequence opened with irnuc.open(): iterate for 2-D frames (copies), or read(count) for a
(k, h, w) chunk. Memory stays about one frame whatever the length.)doc")
      .def_property_readonly("width", [](const PyReader& r) { return r.info().width; })
      .def_property_readonly("height", [](const PyReader& r) { return r.info().height; })
      .def_property_readonly(
          "shape",
          [](const PyReader& r) {
            const auto& i = r.info();
            return py::make_tuple(
                i.frames >= 0 ? py::object(py::int_(i.frames)) : py::object(py::none()), i.height,
                i.width);
          },
          "(frames or None when unknown, h, w)")
      .def_property_readonly("dtype", [](const PyReader& r) { return dtype_of(r.info().type); })
      .def_property_readonly(
          "frames",
          [](const PyReader& r) -> py::object {
            const auto n = r.info().frames;
            return n >= 0 ? py::object(py::int_(n)) : py::object(py::none());
          },
          "number of frames, None for streams")
      .def_property_readonly("format", [](const PyReader& r) { return r.info().format; })
      .def_property_readonly("index", &PyReader::index, "frames read so far")
      .def_property_readonly("path", &PyReader::path)
      .def("__iter__", [](PyReader& r) -> PyReader& { return r; })
      .def("__next__", &PyReader::next)
      .def("read", &PyReader::read, py::arg("count") = py::none(),
           "the next `count` frames (all the rest when None) as a (k, h, w) array; k=0 at the end")
      .def("close", &PyReader::close)
      .def("__enter__", [](PyReader& r) -> PyReader& { return r; })
      .def("__exit__", [](PyReader& r, py::args) { r.close(); })
      .def("__repr__", [](const PyReader& r) { return "irnuc.Reader('" + r.path() + "')"; });

  m.def(
      "open",
      [](py::handle path, const py::kwargs& kw) {
        return std::make_unique<PyReader>(path_str(path), hints_from(kw, "open"));
      },
      py::arg("path"), R"doc(
Opens a sequence for reading frame by frame (see irnuc.read for the formats and hints).)doc");

  // The format lists come from the io library's catalogue (irnuc::formats_text), as the CLI's.
  static const std::string read_doc = R"doc(
Reads a sequence into an (n, h, w) array of the file's dtype (uint8, uint16 or float32).

Formats as `irnuc correct` reads them: )doc" +
                                      formats_text(false) +
                                      R"doc(. Video needs irnuc.has_video
and gives gray uint8, or uint16 above 8 bits per sample; headerless raw (any other name) is
described by the keywords width, height, dtype ("u16"), endian ("little"/"big"), file_header
and frame_header (bytes); max_pixels (default 2**28): the largest frame read from PNG, TIFF,
video or a raw stream. start/count select frames [start, start+count). Raises OSError
(irnuc.IoError) when the file cannot be opened or read, ValueError (irnuc.DataError) for corrupt
or truncated data and for bad hints.)doc";
  m.def("read", &read, py::arg("path"), py::arg("start") = 0, py::arg("count") = py::none(),
        read_doc.c_str());

  static const std::string write_doc = R"doc(
Writes an (n, h, w) or (h, w) array as a sequence; the format comes from the path as for
`irnuc correct -o`: )doc" + formats_text(true) +
                                       R"doc(; raw takes the keywords endian,
file_header, frame_header, video needs irnuc.has_video. Any other extension raises ValueError.
dtype (default: the array's) is "u8"/"u16"/"f32" or a NumPy dtype; integer outputs round
and clamp. codec (video only): "h264" (default, 8-bit), "mpeg4" or "ffv1" (lossless 8/16-bit
gray, .mkv). display: "auto" (percentile AGC, 0.5 %..99.5 % smoothed over ~30 frames),
"fixed:LO:HI" or "none" maps values to 0..255 (0..65535 for 16-bit) for video, PNG, PGM and
TIFF; default auto for 8-bit video, none otherwise (float frames then default to u16). fps
(video only): frames per second, a number or "30000/1001" (default 30). The file appears
only when complete (temporary + rename).)doc";
  m.def("write", &write, py::arg("path"), py::arg("frames"), py::arg("dtype") = py::none(),
        py::arg("codec") = py::none(), py::arg("display") = py::none(), py::arg("fps") = py::none(),
        write_doc.c_str());

  m.def(
      "read_image",
      [](py::handle path) {
        Frame<float> f = read_image(path_str(path));
        return copy_plane(f.view());
      },
      py::arg("path"),
      "One still image (PNG, PGM, first TIFF page or npy frame) as float32 (h, w), stored values.");

  m.def(
      "load_calibration",
      [](py::handle path) {
        Calibration c = load_calibration(path_str(path));
        return py::make_tuple(copy_plane(c.gain.view()), copy_plane(c.offset.view()));
      },
      py::arg("path"), "A calibration file from `irnuc calibrate`: (gain, offset) float32 arrays.");

  m.def(
      "save_calibration",
      [](py::handle path, py::handle gain, py::handle offset) {
        FrameStack g(gain, "gain", true, false), o(offset, "offset", true, false);
        Calibration c{Frame<float>(g.width(), g.height()), Frame<float>(o.width(), o.height())};
        to_float(g.frame(0), c.gain.view());
        to_float(o.frame(0), c.offset.view());
        save_calibration(path_str(path), c);
      },
      py::arg("path"), py::arg("gain"), py::arg("offset"),
      "Saves (gain, offset) as a calibration file (npy float32 (2, h, w)), as `irnuc calibrate`.");

  m.def(
      "calibrate",
      [](py::handle cold, py::handle hot, const py::kwargs& kw) {
        const RawHints h = hints_from(kw, "calibrate");
        auto mean = [&](py::handle obj, const char* what) {
          FrameSource src(obj, what, h);
          TemporalMean acc(src.width(), src.height());
          {
            py::gil_scoped_release nogil;
            AnyConstView v;
            while (src.next(v)) acc.add(v);
          }
          if (acc.count() == 0)
            throw DataError(std::string(what) + " holds no frames", {src.name(), -1});
          return acc.mean();
        };
        const Frame<double> c = mean(cold, "cold"), t = mean(hot, "hot");
        if (c.width() != t.width() || c.height() != t.height())
          throw py::value_error("hot and cold sequences have different frame shapes");
        Calibration cal = two_point_calibration(c, t);
        return py::make_tuple(copy_plane(cal.gain.view()), copy_plane(cal.offset.view()));
      },
      py::arg("cold"), py::arg("hot"), R"doc(
Two-point calibration from a cold and a hot uniform sequence (arrays or paths): returns
(gain, offset) float32 arrays for Corrector("two-point", calibration=(gain, offset)).)doc");
}

}  // namespace irnuc::python
