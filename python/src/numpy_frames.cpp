// SPDX-License-Identifier: Apache-2.0
// NumPy arrays as irnuc frames (see numpy_frames.hpp).
#include "numpy_frames.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

#include "irnuc/error.hpp"
#include "irnuc/memory_budget.hpp"

namespace irnuc::python {

namespace {

constexpr char kForeignOrder = std::endian::native == std::endian::little ? '>' : '<';

py::module_ numpy() { return py::module_::import("numpy"); }

std::string dtype_name(const py::dtype& dt) { return py::str(py::handle(dt)).cast<std::string>(); }

// The pixel type of an array's dtype, ignoring byte order; ValueError for anything else.
PixelType pixel_type_of_dtype(const py::dtype& dt, const std::string& what) {
  const char k = dt.kind();
  const auto size = dt.itemsize();
  if (k == 'u' && size == 1) return PixelType::u8;
  if (k == 'u' && size == 2) return PixelType::u16;
  if (k == 'f' && size == 4) return PixelType::f32;
  throw py::value_error(what + " must be uint8, uint16 or float32, got " + dtype_name(dt) +
                        " (convert it with .astype(numpy.float32))");
}

// Any real array or sequence of frames as an array of a pixel type: uint8/uint16/float32 arrays
// as they are (viewed in place), every other real dtype converted once to float32, anything
// else array-like through numpy.asarray first.
py::array pixel_array(py::handle obj, const std::string& what) {
  py::object o = py::reinterpret_borrow<py::object>(obj);
  if (!py::isinstance<py::array>(o)) {
    if (is_path(o) || o.is_none())
      throw py::value_error(what + " must be a NumPy array or a sequence of 2-D frames, got " +
                            py::str(py::type::of(o).attr("__name__")).cast<std::string>());
    // A generator or other one-pass iterable: numpy.asarray would make a 0-D object array.
    if (!py::isinstance<py::sequence>(o) && !py::hasattr(o, "__array__") &&
        !py::hasattr(o, "__array_interface__") && py::hasattr(o, "__iter__"))
      o = py::list(o);
    try {
      o = numpy().attr("asarray")(o);
    } catch (py::error_already_set& e) {
      if (!e.matches(PyExc_ValueError) && !e.matches(PyExc_TypeError)) throw;
      throw py::value_error(what +
                            " is not a regular stack of frames (every frame must have "
                            "the same (h, w) shape): " +
                            std::string(e.what()));
    }
  }
  auto a = py::reinterpret_borrow<py::array>(o);
  const py::dtype dt = a.dtype();
  const char k = dt.kind();
  const auto size = dt.itemsize();
  if ((k == 'u' && (size == 1 || size == 2)) || (k == 'f' && size == 4)) return a;
  if (k == 'b' || k == 'i' || k == 'u' || k == 'f')
    return numpy().attr("asarray")(a, py::dtype::of<float>());
  if (k == 'c')
    throw py::value_error(what + " is complex (" + dtype_name(dt) +
                          "): pass its real part or magnitude (numpy.abs)");
  throw py::value_error(what + " must hold real numbers (bool, integers or floats), got " +
                        dtype_name(dt));
}

bool aligned(const py::array& a) { return a.attr("flags").attr("aligned").cast<bool>(); }

// [lo, hi) of the bytes an array's elements occupy, whatever the signs of its strides.
std::pair<const char*, const char*> bounds(const py::array& a) {
  const char* p = static_cast<const char*>(a.data());
  if (a.size() == 0) return {p, p};
  const char *lo = p, *hi = p + a.itemsize();
  for (py::ssize_t d = 0; d < a.ndim(); ++d) {
    const py::ssize_t ext = (a.shape(d) - 1) * a.strides(d);
    (ext < 0 ? lo : hi) += ext;
  }
  return {lo, hi};
}

// Whether the last two axes form frames FrameView can address: samples contiguous, rows a
// positive whole number of samples apart and at least a row long.
bool rows_viewable(const py::array& a, int h, int w, py::ssize_t item) {
  const py::ssize_t nd = a.ndim();
  if (w > 1 && a.strides(nd - 1) != item) return false;
  if (h > 1) {
    const py::ssize_t rs = a.strides(nd - 2);
    if (rs <= 0 || rs % item != 0 || rs / item < w) return false;
  }
  return true;
}

int checked_dim(py::ssize_t v, const std::string& what, const char* axis) {
  if (v < 1) throw py::value_error(what + " has an empty " + axis + " axis (size 0)");
  if (v > (1 << 20))
    throw py::value_error(what + ": " + axis + " " + std::to_string(v) + " is above 1048576");
  return static_cast<int>(v);
}

}  // namespace

py::dtype dtype_of(PixelType t) {
  switch (t) {
    case PixelType::u8: return py::dtype::of<std::uint8_t>();
    case PixelType::u16: return py::dtype::of<std::uint16_t>();
    case PixelType::f32: break;
  }
  return py::dtype::of<float>();
}

PixelType parse_dtype(py::handle dt) {
  if (py::isinstance<py::str>(dt)) {
    const std::string s = dt.cast<std::string>();
    if (s == "u8" || s == "u16" || s == "f32") return parse_pixel_type(s);
  }
  py::dtype d;
  try {
    d = py::dtype::from_args(py::reinterpret_borrow<py::object>(dt));
  } catch (py::error_already_set&) {
    throw py::value_error("dtype " + py::repr(dt).cast<std::string>() +
                          " is not a NumPy dtype (use uint8, uint16 or float32)");
  }
  return pixel_type_of_dtype(d, "dtype");
}

FrameStack::FrameStack(py::handle obj, const std::string& what, bool allow2, bool allow3) {
  arr_ = pixel_array(obj, what);
  ndim_ = static_cast<int>(arr_.ndim());
  if (!((allow2 && ndim_ == 2) || (allow3 && ndim_ == 3))) {
    const std::string want = allow2 && allow3 ? "2-D (h, w) or 3-D (n, h, w)"
                             : allow2         ? "2-D (h, w)"
                                              : "3-D (n, h, w)";
    throw py::value_error(what + " must be a " + want + " array, got " + std::to_string(ndim_) +
                          "-D with shape " + py::str(arr_.attr("shape")).cast<std::string>());
  }
  type_ = pixel_type_of_dtype(arr_.dtype(), what);
  h_ = checked_dim(arr_.shape(ndim_ - 2), what, "height");
  w_ = checked_dim(arr_.shape(ndim_ - 1), what, "width");
  n_ = ndim_ == 3 ? arr_.shape(0) : 1;
  const py::ssize_t item = arr_.itemsize();
  // Foreign byte order, unaligned memory or a layout rows cannot describe: one native copy.
  if (arr_.dtype().byteorder() == kForeignOrder || !aligned(arr_) ||
      !rows_viewable(arr_, h_, w_, item))
    arr_ = numpy().attr("ascontiguousarray")(arr_, dtype_of(type_));
  base_ = static_cast<const char*>(arr_.data());
  frame_stride_ = ndim_ == 3 ? arr_.strides(0) : 0;
  row_stride_ = h_ > 1 ? arr_.strides(ndim_ - 2) / item : w_;
}

AnyConstView FrameStack::frame(std::int64_t i) const noexcept {
  return {type_, base_ + i * frame_stride_, w_, h_, row_stride_};
}

std::pair<const char*, const char*> FrameStack::byte_bounds() const noexcept {
  return bounds(arr_);
}

FloatStack::FloatStack(std::int64_t n, int h, int w, bool as_2d) : w_(w), h_(h) {
  if (as_2d)
    arr_ = py::array_t<float>({static_cast<py::ssize_t>(h), static_cast<py::ssize_t>(w)});
  else
    arr_ = py::array_t<float>(
        {static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(h), static_cast<py::ssize_t>(w)});
  base_ = static_cast<char*>(arr_.mutable_data());
  frame_stride_ = static_cast<py::ssize_t>(h) * w * 4;
  row_stride_ = w;
}

FloatStack::FloatStack(py::handle out, std::int64_t n, int h, int w, bool as_2d) : w_(w), h_(h) {
  const std::string shape =
      as_2d ? "(" + std::to_string(h) + ", " + std::to_string(w) + ")"
            : "(" + std::to_string(n) + ", " + std::to_string(h) + ", " + std::to_string(w) + ")";
  if (!py::isinstance<py::array>(out))
    throw py::value_error("out must be a float32 NumPy array of shape " + shape);
  arr_ = py::reinterpret_borrow<py::array>(out);
  const py::dtype dt = arr_.dtype();
  if (dt.kind() != 'f' || dt.itemsize() != 4 || dt.byteorder() == kForeignOrder)
    throw py::value_error("out must be native float32, got " + dtype_name(dt));
  const int nd = as_2d ? 2 : 3;
  bool ok = arr_.ndim() == nd && arr_.shape(nd - 2) == h && arr_.shape(nd - 1) == w &&
            (as_2d || arr_.shape(0) == n);
  if (!ok)
    throw py::value_error("out has shape " + py::str(arr_.attr("shape")).cast<std::string>() +
                          ", expected " + shape);
  if (!arr_.writeable()) throw py::value_error("out is read-only");
  if (!aligned(arr_) || !rows_viewable(arr_, h, w, 4))
    throw py::value_error(
        "out must have contiguous rows (a C-contiguous array or a row slice "
        "of one); this one has strides " +
        py::str(arr_.attr("strides")).cast<std::string>());
  base_ = static_cast<char*>(arr_.mutable_data());
  frame_stride_ = as_2d ? 0 : arr_.strides(0);
  row_stride_ = h > 1 ? arr_.strides(nd - 2) / 4 : w;
}

FrameView<float> FloatStack::frame(std::int64_t i) const noexcept {
  return FrameView<float>(reinterpret_cast<float*>(base_ + i * frame_stride_), w_, h_, row_stride_);
}

std::pair<const char*, const char*> FloatStack::byte_bounds() const noexcept {
  return bounds(arr_);
}

py::object copy_plane(ConstView<float> v) {
  if (v.empty()) return py::none();
  py::array_t<float> a({static_cast<py::ssize_t>(v.height), static_cast<py::ssize_t>(v.width)});
  float* d = a.mutable_data();
  for (int y = 0; y < v.height; ++y)
    std::memcpy(d + static_cast<std::ptrdiff_t>(y) * v.width, v.row(y), sizeof(float) * v.width);
  return a;
}

bool is_path(py::handle obj) {
  return py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj) ||
         py::hasattr(obj, "__fspath__");
}

std::string path_str(py::handle obj) {
  return py::module_::import("os").attr("fsdecode")(obj).cast<std::string>();
}

RawHints make_hints(int width, int height, py::handle dtype, const std::string& endian,
                    long long file_header, long long frame_header) {
  RawHints h;
  if (width < 0 || height < 0)
    throw py::value_error("width and height must be positive, got " + std::to_string(width) +
                          " and " + std::to_string(height));
  h.width = width;
  h.height = height;
  if (!dtype.is_none()) h.type = parse_dtype(dtype);
  if (endian == "little" || endian == "<")
    h.big_endian = false;
  else if (endian == "big" || endian == ">")
    h.big_endian = true;
  else
    throw py::value_error("endian must be 'little' or 'big', got '" + endian + "'");
  if (file_header < 0 || frame_header < 0)
    throw py::value_error("file_header and frame_header are byte counts and must be >= 0");
  h.file_header = static_cast<std::uint64_t>(file_header);
  h.frame_header = static_cast<std::uint64_t>(frame_header);
  return h;
}

FrameSource::FrameSource(py::handle obj, const std::string& what, const RawHints& hints) {
  if (is_path(obj)) {
    name_ = path_str(obj);
    reader_ = open_sequence(name_, hints);
    const SequenceInfo& inf = reader_->info();
    w_ = inf.width;
    h_ = inf.height;
    type_ = inf.type;
  } else {
    name_ = what;
    stack_ = std::make_unique<FrameStack>(obj, what, true, true);
    w_ = stack_->width();
    h_ = stack_->height();
    type_ = stack_->type();
  }
}

bool FrameSource::next(AnyConstView& v) {
  if (reader_) return reader_->next(v);
  if (i_ >= stack_->count()) return false;
  v = stack_->frame(i_++);
  return true;
}

RawHints hints_from(const py::kwargs& kw, const char* fn) {
  int width = 0, height = 0;
  long long fh = 0, frh = 0, max_pixels = kDefaultMaxPixels;
  std::uint64_t max_memory = 0;
  std::string endian = "little";
  py::object dtype = py::none();
  for (auto [k, v] : kw) {
    const std::string key = k.cast<std::string>();
    if (key == "width")
      width = v.cast<int>();
    else if (key == "height")
      height = v.cast<int>();
    else if (key == "dtype")
      dtype = py::reinterpret_borrow<py::object>(v);
    else if (key == "endian")
      endian = v.cast<std::string>();
    else if (key == "file_header")
      fh = v.cast<long long>();
    else if (key == "frame_header")
      frh = v.cast<long long>();
    else if (key == "max_pixels")
      max_pixels = v.cast<long long>();
    else if (key == "max_memory")
      max_memory = parse_byte_size(py::str(v).cast<std::string>());
    else
      throw py::value_error(std::string(fn) + ": unknown keyword '" + key +
                            "' (raw hints: width, height, dtype, endian, file_header, "
                            "frame_header; max_pixels, max_memory)");
  }
  if (max_pixels < 1) throw py::value_error("max_pixels must be at least 1");
  RawHints h = make_hints(width, height, dtype, endian, fh, frh);
  h.max_pixels = max_pixels;
  h.max_memory = max_memory;
  return h;
}

}  // namespace irnuc::python
