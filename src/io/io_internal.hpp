// SPDX-License-Identifier: Apache-2.0
// Pieces shared by the irnuc::io format modules: errors and paths (errors.cpp), natural sort,
// pixel conversion, mapped files, temporaries, the writer skeleton, the per-format factories
// and the format catalogue (formats.cpp).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "irnuc/error.hpp"
#include "irnuc/io.hpp"

namespace irnuc::io_detail {

// ---- errors and paths ----

/// IoError "PATH: [frame N: ]WHAT: strerror(err)".
[[noreturn]] void throw_os(const std::string& path, const std::string& what, int err,
                           std::int64_t frame = -1);
std::string shape_str(int w, int h, PixelType t);
/// Lower-case extension including the dot (".npy"), or "" when there is none.
std::string lower_ext(const std::string& path);
bool is_directory(const std::string& path);
/// Natural order: runs of digits compare as numbers ("f2" < "f10").
bool natural_less(const std::string& a, const std::string& b);
/// Width/height validation shared by readers and writers (1..1<<20, pixels < 2^31).
bool shape_ok(std::int64_t w, std::int64_t h);
/// DataError "WHAT WxH = N pixels is above the frame-size ceiling of M pixels (--max-pixels)"
/// when w·h > max_pixels; InvalidArgument when max_pixels < 1.
void check_ceiling(std::int64_t w, std::int64_t h, std::int64_t max_pixels, const std::string& what,
                   const std::string& path, std::int64_t frame);

constexpr bool kLittleHost = std::endian::native == std::endian::little;

inline AnyConstView make_view(PixelType t, const void* data, int w, int h) {
  return {t, data, w, h, w};
}

/// Copies n samples of `size` bytes, reversing the bytes of each when `swap`.
void copy_samples(const void* src, void* dst, std::size_t n, std::size_t size, bool swap);

/// Converts `in` to `out_type` samples in stored byte order (`big_endian`), contiguous, into
/// `dst` (in.pixels() · pixel_size(out_type) bytes). Integers: round half away, clamp, NaN → 0.
void convert_frame(AnyConstView in, PixelType out_type, bool big_endian, void* dst);

// ---- files ----

/// A read-only private mapping of a whole regular file (empty files map to nothing).
class MappedFile {
 public:
  explicit MappedFile(const std::string& path);  // throws IoError
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  const unsigned char* data() const noexcept { return data_; }
  std::uint64_t size() const noexcept { return size_; }
  /// Drops the resident pages before `offset` so a long sequential read keeps a flat RSS
  /// (the data stays valid: it is re-read from the file if touched again).
  void release_before(std::uint64_t offset) noexcept;

 private:
  unsigned char* data_ = nullptr;
  std::uint64_t size_ = 0;
  std::uint64_t released_ = 0;
};

/// True when `path` names a regular file (so it can be mapped); false for FIFOs, devices.
bool is_regular_file(const std::string& path);

struct FileCloser {
  void operator()(std::FILE* f) const noexcept { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;
/// fopen(path, "rb") or IoError "PATH: [frame N: ]cannot open: strerror".
FilePtr open_read(const std::string& path, std::int64_t frame);

/// A temporary beside a destination: a file (whose descriptor is handed to the caller) or a
/// directory. Removed on destruction unless commit() put it into place.
///
/// Kills leave nothing behind: a file is created unnamed (O_TMPFILE) where the file system
/// allows, so the kernel drops it if the process dies, and is linked in only at commit();
/// otherwise (and for folders) it lives in a folder ".NAME.irnuc-tmp.HEX" (HEX: 128 random
/// bits) whose marker file we hold flock'ed, registered for removal by
/// remove_unfinished_temporaries() (the CLI's SIGINT/SIGTERM handlers); and creating any
/// temporary first removes such folders left by dead processes in the same folder: only those
/// whose marker can be locked and reads as ours, never a file by its name or a PID.
/// O(entries of that folder).
class TempPath {
 public:
  /// `fd` receives a descriptor of the new file (the caller closes it; the temporary keeps its
  /// own until commit). An existing destination that is neither a regular file nor a folder (a
  /// device such as /dev/null, a FIFO) is opened and written in place instead: commit and
  /// discard then do nothing to it.
  static TempPath file(const std::string& dest, int& fd);
  static TempPath directory(const std::string& dest);
  TempPath(TempPath&& o) noexcept;
  TempPath& operator=(TempPath&&) = delete;
  TempPath(const TempPath&) = delete;
  ~TempPath();
  /// A path that opens the temporary (for an unnamed file: "/proc/self/fd/N", valid until
  /// commit or discard).
  const std::string& path() const noexcept { return tmp_; }
  const std::string& dest() const noexcept { return dest_; }
  /// Renames (or links) the temporary over the destination (a directory destination that
  /// exists is swapped out and deleted). Throws IoError.
  void commit();
  /// Removes the temporary now (idempotent, never throws).
  void discard() noexcept;

 private:
  TempPath(std::string dest, std::string tmp, bool dir)
      : dest_(std::move(dest)), tmp_(std::move(tmp)), dir_(dir) {}
  std::string dest_, tmp_;
  std::string box_;  ///< the marked folder holding (or being) the temporary ("": unnamed, direct)
  bool dir_ = false;
  bool direct_ = false;
  bool live_ = true;
  int unnamed_fd_ = -1;  ///< the O_TMPFILE file's own descriptor (-1: a named temporary)
  int lock_fd_ = -1;     ///< box_'s marker, flock'ed while the temporary lives
  int slot_ = -1;        ///< its entry for the signal-time cleanup (-1: none)
};

/// A new temporary name ".BASE.irnuc-tmp.HEX" beside `dest` (HEX: 128 random bits).
std::string temp_name(const std::string& dest);
/// Registers a named temporary for remove_unfinished_temporaries(); returns its slot, or -1
/// when the table is full or the path too long (it is then only removed by the stale sweep).
int register_temp(const std::string& path, bool dir) noexcept;
void unregister_temp(int slot) noexcept;
/// Removes, in the folder of `dest`, the temporary folders that provably a dead irnuc made
/// (their marker locks and reads as ours); a destination such a folder holds moved aside is put
/// back when nothing took its place. Never throws.
void remove_stale_temporaries(const std::string& dest) noexcept;

/// Flushes and closes `f` (set to null), then renames `tmp` into place; IoError naming `path`
/// when any of it fails (the temporary is then discarded by its destructor).
void close_and_commit(std::FILE*& f, TempPath& tmp, const std::string& path);
/// Closes `f` if open and removes the temporary. Never throws.
void close_and_discard(std::FILE*& f, TempPath& tmp) noexcept;

/// Removes a directory holding only plain files (our frame folders). Never throws.
void remove_flat_dir(const std::string& path) noexcept;

/// fwrite of all bytes or IoError naming `path` (and `frame`).
void write_all(std::FILE* f, const void* data, std::size_t n, const std::string& path,
               std::int64_t frame);
/// Writes n zero bytes.
void write_zeros(std::FILE* f, std::uint64_t n, const std::string& path, std::int64_t frame);

// ---- display stretch ----

// Public (irnuc/io.hpp) since the GStreamer element stretches as the writers do.
using irnuc::DisplayMapper;

// ---- writer skeleton ----

/// Common writer behaviour: shape checks, conversion into one reused buffer, the committed and
/// failed states (any exception from the format hooks marks the writer failed and discards).
class WriterBase : public SequenceWriter {
 public:
  WriterBase(std::string path, int width, int height, PixelType type, bool big_endian);
  void write(AnyConstView frame) final;
  void commit() final;

 protected:
  /// Installs the display stretch applied to every frame before conversion to type_ (u8: to
  /// 0..255, u16: to 0..65535). none/preset install nothing. InvalidArgument for f32.
  void set_display(const DisplayStretch& s);

  /// Stores one converted frame: contiguous samples of type_, byte order big_endian_.
  virtual void put_frame(const unsigned char* bytes, std::int64_t index) = 0;
  virtual void finish(std::int64_t frames) = 0;
  /// Drops the partial output; called on failure and by derived destructors when not committed.
  virtual void abandon() noexcept = 0;

  std::string path_;
  int width_, height_;
  PixelType type_;
  bool big_endian_;
  std::int64_t written_ = 0;
  bool committed_ = false;
  bool failed_ = false;

 private:
  std::vector<unsigned char> buf_;
  std::unique_ptr<DisplayMapper> display_;
  std::vector<float> display_buf_;
};

// ---- still images (PNG in png.cpp, PGM in pgm.cpp) ----

/// A decoded image: contiguous native-order gray samples of `type` (u8 or u16).
struct ImageBuffer {
  int width = 0, height = 0;
  PixelType type = PixelType::u8;
  std::vector<unsigned char> pixels;
  std::vector<unsigned char> scratch;  ///< decoder staging (colour rows), reused
  AnyConstView view() const { return make_view(type, pixels.data(), width, height); }
};

/// Decode into `img` (buffers reused); errors are DataError/IoError naming `path` and `frame`.
/// PNG: refused before allocating when above `max_pixels` or when the declared image needs more
/// than deflate's 1032:1 ceiling lets the file hold. PGM: refused when the file is too short.
void decode_png(const std::string& path, ImageBuffer& img, std::int64_t frame,
                std::int64_t max_pixels = kDefaultMaxPixels);
void decode_pgm(const std::string& path, ImageBuffer& img, std::int64_t frame);
/// Encode u8/u16 contiguous native samples (gray) to an open stream; errors name path/frame.
void encode_png(std::FILE* f, const std::string& path, std::int64_t frame, PixelType t,
                const void* pixels, int w, int h);
void encode_pgm(std::FILE* f, const std::string& path, std::int64_t frame, PixelType t,
                const void* pixels, int w, int h);

// ---- npy ----

struct NpyHeader {
  PixelType type = PixelType::u8;
  bool big_endian = false;
  std::vector<std::int64_t> shape;
  std::uint64_t data_offset = 0;  ///< bytes from the file start to the array data
};
/// Parses the magic, version and header dict of an npy file held in memory.
NpyHeader parse_npy_header(const unsigned char* data, std::uint64_t size, const std::string& path);
/// The full header (magic..'\n') for a (frames, h, w) array, padded to `total` bytes (0: the
/// smallest multiple of 64 that leaves room for a 20-digit frame count).
std::string make_npy_header(PixelType t, bool big_endian, const std::vector<std::int64_t>& shape,
                            std::size_t total = 0);
/// The reserved header size make_npy_header(t, be, {N, h, w}) uses for any N.
std::size_t npy_reserved_header(PixelType t, bool big_endian, int h, int w);

// ---- factories ----

std::unique_ptr<SequenceReader> open_raw_file(const std::string& path, const RawHints& hints);
std::unique_ptr<SequenceReader> open_npy(const std::string& path);
std::unique_ptr<SequenceReader> open_tiff(const std::string& path,
                                          std::int64_t max_pixels = kDefaultMaxPixels);
std::unique_ptr<SequenceReader> open_image_folder(const std::string& path,
                                                  std::int64_t max_pixels = kDefaultMaxPixels);
std::unique_ptr<SequenceReader> open_single_image(const std::string& path,
                                                  std::int64_t max_pixels = kDefaultMaxPixels);
/// load_calibration() of the already mapped `map` of `path` (one open for a file whose kind is
/// told from its bytes, see load_start_file()).
Calibration load_calibration(std::unique_ptr<MappedFile> map, const std::string& path);
/// Frames at `first` + k·`step` bytes in a mapped file: views into the mapping when the byte
/// order is native and the samples aligned, else copied (and swapped) into one buffer.
std::unique_ptr<SequenceReader> make_mapped_reader(std::unique_ptr<MappedFile> map,
                                                   SequenceInfo info, std::uint64_t first,
                                                   std::uint64_t step, bool big_endian,
                                                   std::uint64_t frame_header = 0);
std::unique_ptr<SequenceReader> make_stream_reader(std::FILE* in, bool owned, const RawHints& hints,
                                                   const std::string& name,
                                                   const std::string& format);
void check_raw_hints(const RawHints& hints, const std::string& path);

/// Throws InvalidArgument when `hints` asks for a display stretch a data format cannot take.
void check_no_display(const RawHints& hints, const std::string& path, const char* format);

// ---- video (the optional irnuc::video installs these) ----

struct VideoBackend {
  std::unique_ptr<SequenceReader> (*open)(const std::string& path, const RawHints& hints);
  std::unique_ptr<SequenceWriter> (*create)(const std::string& path, int w, int h, PixelType t,
                                            const RawHints& hints);
};
void set_video_backend(const VideoBackend* backend);
const VideoBackend* video_backend();  ///< null when video is absent or not enabled
/// InvalidArgument "PATH: is a video: irnuc was built without video support ..." (or: not
/// enabled in this program).
[[noreturn]] void throw_no_video(const std::string& path);

std::unique_ptr<SequenceWriter> create_raw_file(const std::string& path, int w, int h, PixelType t,
                                                const RawHints& hints);
std::unique_ptr<SequenceWriter> create_npy(const std::string& path, int w, int h, PixelType t,
                                           bool big_endian);
std::unique_ptr<SequenceWriter> create_tiff(const std::string& path, int w, int h, PixelType t,
                                            bool big_endian, const DisplayStretch& display = {});
std::unique_ptr<SequenceWriter> create_image_folder(const std::string& path, int w, int h,
                                                    PixelType t, bool pgm,
                                                    const DisplayStretch& display = {});
std::unique_ptr<SequenceWriter> create_single_image(const std::string& path, int w, int h,
                                                    PixelType t, bool pgm,
                                                    const DisplayStretch& display = {});

}  // namespace irnuc::io_detail

namespace irnuc::io_detail {

// ---- the format catalogue (formats.cpp) ----

/// One file format chosen by its extension: what it is called in help and errors, its
/// extensions, its reader, writer and still-image reader (null: not read or written that way).
/// Folders, stdin/stdout and headerless raw input (no extension of its own) are not extension
/// formats: open_sequence and create_sequence handle them around the table.
struct Format {
  FileFormat about;  ///< name, extensions and what the files hold (public, file_formats())
  std::unique_ptr<SequenceReader> (*open)(const std::string& path, const RawHints& hints);
  std::unique_ptr<SequenceWriter> (*create)(const std::string& path, int w, int h, PixelType t,
                                            const RawHints& hints);
  Frame<float> (*image)(const std::string& path);
};
/// Every format, in the order help and errors list them.
const std::vector<Format>& formats();
/// The format that reads (writing = false) or writes files with extension `ext` (lower-case,
/// with the dot), or null.
const Format* format_for(const std::string& ext, bool writing);

}  // namespace irnuc::io_detail
