// SPDX-License-Identifier: Apache-2.0
// NumPy arrays as irnuc frames: validated, strided, zero-copy views shared by every binding file.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "irnuc/frame.hpp"
#include "irnuc/io.hpp"

namespace irnuc::python {

namespace py = pybind11;

/// The NumPy dtype of an irnuc pixel type (native byte order).
py::dtype dtype_of(PixelType t);
/// The irnuc pixel type of a NumPy dtype given by any spelling numpy.dtype() accepts
/// ("uint16", "u2", numpy.float32, "u16", "f32"); ValueError otherwise.
PixelType parse_dtype(py::handle dt);

/// A read-only stack of frames over a 2-D (h, w) or 3-D (n, h, w) array, or anything
/// numpy.asarray makes one of (a list or other iterable of equal-shape 2-D frames).
/// uint8/uint16/float32 arrays are read in place; every other real dtype (bool, int8..int64,
/// uint32/uint64, float16, float64, longdouble) is converted once to float32 (integers of
/// magnitude ≤ 2^24 exactly, the rest rounded to nearest, relative error ≤ 2^-24; beyond
/// ±3.4e38 → ±inf, a bad sample); complex, text and object arrays are a ValueError.
/// Frames are handed out as strided views into the array's own memory (no copy) whenever the
/// last axis is contiguous and rows are a positive whole number of samples apart; other layouts
/// (and a non-native byte order) are copied once into a C-contiguous native array, because the
/// correctors only accept row-strided frames. The array is kept alive by this object.
class FrameStack {
 public:
  /// `what` names the argument in error messages ("frame", "frames", "truth"...). ndim must be
  /// 2 when allow2 only, 3 when allow3 only; a 2-D array is one frame.
  FrameStack(py::handle obj, const std::string& what, bool allow2, bool allow3);
  std::int64_t count() const noexcept { return n_; }
  int width() const noexcept { return w_; }
  int height() const noexcept { return h_; }
  PixelType type() const noexcept { return type_; }
  bool is_2d() const noexcept { return ndim_ == 2; }
  /// Frame i (0 ≤ i < count()); a view valid while this object lives. Needs no GIL.
  AnyConstView frame(std::int64_t i) const noexcept;
  /// Lowest and one-past-highest byte the array's frames occupy (for overlap checks).
  std::pair<const char*, const char*> byte_bounds() const noexcept;

 private:
  py::array arr_;
  PixelType type_ = PixelType::f32;
  int ndim_ = 0;
  std::int64_t n_ = 0;
  int w_ = 0, h_ = 0;
  const char* base_ = nullptr;
  py::ssize_t frame_stride_ = 0;   // bytes
  std::ptrdiff_t row_stride_ = 0;  // elements
};

/// A writable float32 destination of shape (h, w) or (n, h, w): either a caller's `out=` array
/// (validated: float32, native, writeable, the expected shape, rows strided but samples
/// contiguous) or a new C-contiguous array.
class FloatStack {
 public:
  /// Allocates a new array of the shape.
  FloatStack(std::int64_t n, int h, int w, bool as_2d);
  /// Validates the caller's array `out` for that shape; ValueError explains what is wrong.
  FloatStack(py::handle out, std::int64_t n, int h, int w, bool as_2d);
  FrameView<float> frame(std::int64_t i) const noexcept;
  const py::array& array() const noexcept { return arr_; }
  std::pair<const char*, const char*> byte_bounds() const noexcept;

 private:
  py::array arr_;
  char* base_ = nullptr;
  int w_ = 0, h_ = 0;
  py::ssize_t frame_stride_ = 0;
  std::ptrdiff_t row_stride_ = 0;
};

/// A new C-contiguous float32 (h, w) array holding a copy of `v` (None when v is empty).
py::object copy_plane(ConstView<float> v);

using irnuc::to_float;  // any view into a float view of the same shape (core)

/// True for str and os.PathLike objects (treated as file paths by the bindings).
bool is_path(py::handle obj);
/// os.fspath(obj) as a std::string.
std::string path_str(py::handle obj);

/// Raw-file hints from keyword values (width, height, dtype, endian, file_header,
/// frame_header); ValueError for bad values.
RawHints make_hints(int width, int height, py::handle dtype, const std::string& endian,
                    long long file_header, long long frame_header);

/// The same from a call's **kwargs; any other keyword is a ValueError naming `fn`.
RawHints hints_from(const py::kwargs& kw, const char* fn);

/// Frames from either a NumPy array (FrameStack) or a file opened with open_sequence, read one
/// at a time: what evaluate() and calibrate() accept.
class FrameSource {
 public:
  FrameSource(py::handle obj, const std::string& what, const RawHints& hints);
  int width() const noexcept { return w_; }
  int height() const noexcept { return h_; }
  PixelType type() const noexcept { return type_; }
  const std::string& name() const noexcept { return name_; }
  /// The next frame, false at the end. Needs no GIL.
  bool next(AnyConstView& v);

 private:
  std::unique_ptr<FrameStack> stack_;
  std::unique_ptr<SequenceReader> reader_;
  std::int64_t i_ = 0;
  int w_ = 0, h_ = 0;
  PixelType type_ = PixelType::f32;
  std::string name_;
};

}  // namespace irnuc::python
