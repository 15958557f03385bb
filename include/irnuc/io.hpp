// SPDX-License-Identifier: Apache-2.0
// Sequence I/O: read and write frame sequences (npy, multi-page TIFF, headerless raw, folders of
// PNG/PGM frames, raw on stdin/stdout, video through the optional irnuc::video), still images and
// two-point calibration files.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "irnuc/frame.hpp"
#include "irnuc/state.hpp"
#include "irnuc/two_point.hpp"

namespace irnuc {

/// How sample values are mapped to the displayable range of an 8/16-bit output (0..255 or
/// 0..65535) before rounding and clamping: for looking at a sequence, not for measuring it.
struct DisplayStretch {
  enum class Mode {
    preset,  ///< the format's default: auto for 8-bit video (H.264, MPEG-4), none for the rest
    none,    ///< values stored as they are (rounded, clamped to the type's range)
    fixed,   ///< lo → 0 and hi → the type's maximum, linearly (clamped outside)
    agc,     ///< automatic gain control: per-frame 0.5 % and 99.5 % percentiles, each
             ///< exponentially smoothed over about 30 frames, mapped like fixed
  };
  Mode mode = Mode::preset;
  double lo = 0, hi = 0;  ///< in input DN, for fixed (lo < hi)
};

/// Parses "auto", "none" or "fixed:LO:HI" (LO < HI, finite). Throws InvalidArgument otherwise.
DisplayStretch parse_display(const std::string& text);

/// A fixed or agc display stretch applied frame by frame, as the 8/16-bit writers and the
/// GStreamer element apply it: agc keeps its smoothed percentiles from one frame to the next, so
/// one mapper serves one sequence. Not for none or preset (those map nothing: have no mapper).
class DisplayMapper {
 public:
  DisplayMapper(const DisplayStretch& s, double out_max);
  /// Maps `in` to floats in about [0, out_max] (clamped later by the conversion) into `out`,
  /// returning a contiguous f32 view of it.
  AnyConstView apply(const AnyConstView& in, std::vector<float>& out);

 private:
  void percentiles(const AnyConstView& in, double& lo, double& hi);
  DisplayStretch s_;
  double out_max_;
  bool started_ = false;
  double lo_ = 0, hi_ = 0;
  std::vector<float> sample_;
};

/// The default frame-size ceiling of readers (RawHints::max_pixels): 2^28 pixels (1 GiB of
/// float32), far above any infrared sensor, low enough that a crafted header cannot ask for
/// tens of gigabytes.
inline constexpr std::int64_t kDefaultMaxPixels = std::int64_t{1} << 28;

/// A frame rate (frames per second) or a time base (seconds per tick) as a fraction num/den;
/// {0, 1} (num = 0) stands for "unknown" (formats that carry no timing: raw, npy, images).
struct Rational {
  int num = 0;
  int den = 1;  ///< > 0
  bool known() const { return num > 0 && den > 0; }
  double value() const { return known() ? static_cast<double>(num) / den : 0.0; }
  friend bool operator==(const Rational&, const Rational&) = default;
};

/// Parses a frame rate: "30", "29.97" (to 1/1000) or "30000/1001"; > 0 and ≤ 10^6 frames/s.
/// Throws InvalidArgument otherwise.
Rational parse_frame_rate(const std::string& text);

/// How to interpret headerless raw data (raw files, and "-"), and how writers encode (codec,
/// display). The raw fields are ignored for self-describing formats (npy, TIFF, PNG, PGM, video).
struct RawHints {
  int width = 0;   ///< pixels per row, > 0 (required for raw input)
  int height = 0;  ///< rows per frame, > 0 (required for raw input)
  PixelType type = PixelType::u16;
  bool big_endian = false;         ///< byte order of u16/f32 samples; u8 ignores it
  std::uint64_t file_header = 0;   ///< bytes skipped once at the start of the file (written as 0s)
  std::uint64_t frame_header = 0;  ///< bytes skipped before every frame (written as 0s, or as
                                   ///< SequenceWriter::set_frame_header gives them)
  /// Readers only: the largest frame (width × height, in pixels, > 0) a reader allocates for
  /// when the file cannot prove its size: compressed or tiled images (PNG, TIFF, video) and raw
  /// streams. A larger declared frame is refused (DataError) before anything is allocated.
  /// Uncompressed files (npy, raw, PGM, uncompressed TIFF) are also bounded by their size: a
  /// header declaring more data than the file holds is refused whatever this is.
  std::int64_t max_pixels = kDefaultMaxPixels;
  /// Readers and the runs built on them: the memory budget in bytes (irnuc/memory_budget.hpp),
  /// 0 for the default, half the memory the machine has available. A sequence whose reader
  /// alone needs more is refused by open_sequence (DataError), a run whose readers, rings,
  /// writer and method need more by the job before its first frame.
  std::uint64_t max_memory = 0;
  /// Readers of video only: a step between two consecutive frames' timestamps of more than 1.5
  /// times the frame's duration (as the container states it, else one period of the stream's
  /// average rate) means frames are missing, e.g. a damaged Matroska cluster the demuxer skipped.
  /// By default that is a DataError naming the file, the frame after the gap and the time
  /// missing; with allow_gaps the reader reads on and reports every gap in one warning.
  /// Variable-rate video without stated frame durations may need allow_gaps.
  bool allow_gaps = false;
  /// Readers: receives what a reader read past because the hints allowed it (the gaps of
  /// allow_gaps: their count and total time), once per reader, from the thread calling next(),
  /// when the sequence ends or the reader is destroyed. Null: nothing is reported.
  std::function<void(const std::string& message)> warn = {};
  /// Writers of video only: "" (default: "h264", 8-bit), "h264" (libx264, or another H.264
  /// encoder, else MPEG-4 part 2 when the FFmpeg build has none), "mpeg4", or "ffv1" (lossless,
  /// 8/16-bit gray, .mkv only).
  std::string codec = {};
  /// Writers of video, PNG, PGM and TIFF (8/16-bit): the display stretch. Anything but preset
  /// is refused by the data formats (npy, raw, float TIFF).
  DisplayStretch display = {};
  /// Writers of video only: frames per second (unknown: 30) and the stream's time base
  /// (unknown: 1 / frame_rate). The container may refine the time base (MP4 multiplies a
  /// coarse one up to ≥ 10000 ticks/s, Matroska keeps 1/1000), as FFmpeg's own muxing does.
  Rational frame_rate = {};
  Rational time_base = {};
};

/// The extensions (lower-case, with the dot) open_sequence reads as video through irnuc::video.
const std::vector<std::string>& video_read_extensions();
/// The extensions create_sequence writes as video (".mp4", ".mkv").
const std::vector<std::string>& video_write_extensions();
/// The extensions create_sequence writes as headerless raw (".raw", ".bin", ".dat", ".u8",
/// ".u16", ".f32").
const std::vector<std::string>& raw_write_extensions();
/// One file format of irnuc::io's catalogue (each format is declared once, in src/io/formats.cpp;
/// help text, error messages and the format choice of open_sequence/create_sequence read it).
struct FileFormat {
  std::string name;                    ///< "npy", "tiff", "png", "pgm", "video", "raw"
  std::string label;                   ///< as help and errors list it: ".tif/.tiff"
  std::vector<std::string> read_ext;   ///< extensions open_sequence reads (lower-case, dot)
  std::vector<std::string> write_ext;  ///< extensions create_sequence writes
  bool floats = false;                 ///< stores f32 samples (else u8/u16 only)
  bool single_frame = false;           ///< a file holds one frame (a still image)
};
/// The catalogue, in the order help and errors list the formats.
const std::vector<FileFormat>& file_formats();
/// The format that reads (writing = false) or writes `path`, chosen by its extension; null for
/// a path no format claims (folders, "-", raw input without a raw extension).
const FileFormat* file_format(const std::string& path, bool writing);
/// "FORMAT, FORMAT, ..." of every format irnuc reads (writing = false) or writes, with folders,
/// raw and stdin/stdout, for help text and error messages.
std::string formats_text(bool writing);
/// The extension of `path`, lower-case, with the dot ("" if none).
std::string file_extension(const std::string& path);

/// A float sample as an integer output sample, as every writer (and the GStreamer element)
/// stores u8/u16: round half away from zero, NaN and negatives to 0, values at or above the
/// type's maximum to it.
template <class D>
inline D round_sample(float v) noexcept {
  constexpr float kMax = static_cast<float>(std::numeric_limits<D>::max());
  if (!(v > 0.0f)) return 0;  // also NaN
  if (v >= kMax) return std::numeric_limits<D>::max();
  // std::round, inline: the whole part, plus one when the fraction (v − trunc(v), exact) is at
  // least a half.
  const int t = static_cast<int>(v);
  return static_cast<D>(t + (v - static_cast<float>(t) >= 0.5f ? 1 : 0));
}

/// True when this build of irnuc has video support (IRNUC_WITH_VIDEO) and it is enabled in this
/// process (irnuc::enable_video() from irnuc/video.hpp, which the CLI and Python module call).
bool video_enabled();

/// What a reader found out about its sequence when it was opened.
struct SequenceInfo {
  int width = 0;
  int height = 0;
  PixelType type = PixelType::u16;
  std::int64_t frames = 0;  ///< number of frames; -1 when unknown in advance (streams)
  /// "npy", "tiff", "raw", "png-dir", "pgm-dir", "stdin"; also "png"/"pgm" for a single image
  /// file and "stream" for a raw FIFO or a FILE* given to open_raw_stream.
  std::string format;
  /// Video only: the stream's average frame rate and time base as the container states them
  /// (unknown, num = 0, for every other format and for a video that states none).
  Rational frame_rate = {};
  Rational time_base = {};
};

/// Reads a sequence frame by frame. Memory stays bounded by about one frame whatever the length.
/// Not thread-safe; one reader per thread.
class SequenceReader {
 public:
  virtual ~SequenceReader();
  virtual const SequenceInfo& info() const = 0;
  /// Sets `frame` to the next frame and returns true, or returns false at the end (and on every
  /// later call). The view (info().width × info().height, contiguous, info().type) is valid until
  /// the next call or the reader's destruction. Raw and npy files of native byte order are
  /// memory-mapped and returned without copying; other formats decode into one reused buffer.
  /// Throws DataError (corrupt or truncated frame, naming path and frame) or IoError.
  virtual bool next(AnyConstView& frame) = 0;
  /// Frames returned by next() so far (0 before the first call).
  virtual std::int64_t index() const;
  /// True when every view next() returns stays valid until the reader is destroyed (a
  /// memory-mapped file read without conversion): a consumer may then hold several frames at
  /// once without copying them.
  virtual bool views_persist() const { return false; }
  /// The RawHints::frame_header bytes that preceded the frame next() returned last, in a raw
  /// file or stream read with a frame header (valid as long as that frame's view); empty for
  /// every other format and before the first frame.
  virtual std::span<const unsigned char> frame_header() const { return {}; }

 protected:
  std::int64_t index_ = 0;
};

/// Opens a sequence for reading, choosing the format from the path:
///  - "-": raw frames on stdin described by `hints` (frames = -1);
///  - a directory: one PNG or PGM image per frame, in natural name order ("f2" before "f10");
///  - ".npy": uint8, uint16 or float32 (either byte order), shape (frames, h, w) or (h, w);
///  - ".tif"/".tiff": multi-page 8/16-bit unsigned or 32-bit float gray, strips or tiles;
///  - ".png"/".pgm": a single image as a one-frame sequence;
///  - a video extension (video_read_extensions(): .avi .mp4 .mkv .mov ...): decoded by FFmpeg
///    through irnuc::video, converted to gray u16 when the source has more than 8 bits per
///    sample, else u8 (frames = the container's count, -1 when it does not store one);
///    InvalidArgument when video support is absent or not enabled;
///  - anything else: headerless raw described by `hints` (width and height required).
/// Reads only headers (for TIFF, the chain of page directories; for folders, the listing and the
/// first image), checks the size of raw and npy files against the frame count (so a truncated
/// raw or npy file fails here, naming the frame), O(1) memory. A raw path that is not a regular
/// file (FIFO, /dev/stdin) is read as a stream (frames = -1).
/// A folder entry named like a frame (*.png, *.pgm) that is not a readable regular file (a
/// dangling symlink, a sub-folder) is refused (DataError naming it), never skipped.
/// Frames above hints.max_pixels (compressed/tiled/streamed) or declaring more data than the
/// file holds are refused before any allocation; an allocation that fails anyway (std::bad_alloc,
/// at open or in next()) is rethrown as DataError naming the path and the frame.
/// Throws InvalidArgument (raw without width/height, bad hints), IoError (cannot open), DataError
/// (bad header, truncated raw/npy data, unsupported pixel format, frame too large).
std::unique_ptr<SequenceReader> open_sequence(const std::string& path, const RawHints& hints = {});

/// Reads raw frames described by `hints` from an open stream (a pipe, stdin, a file), e.g. for
/// tests or embedding. The stream is not closed; `name` is used in error messages. frames = -1.
std::unique_ptr<SequenceReader> open_raw_stream(std::FILE* in, const RawHints& hints,
                                                const std::string& name = "-");

/// Writes a sequence frame by frame into a temporary file (or folder) beside the destination,
/// renamed into place by commit(): a failed or abandoned write never leaves partial output.
/// Not thread-safe.
class SequenceWriter {
 public:
  /// Removes the temporary file or folder when commit() was not called (or failed).
  virtual ~SequenceWriter();
  /// Appends one frame of the writer's width×height, any stride. u8/u16/f32 input is converted
  /// to the writer's type: to integers by rounding half away from zero and clamping to the
  /// type's range (NaN → 0, no rescaling), to float exactly. O(W·H); memory stays at about one
  /// frame (raw, npy and TIFF reuse one conversion buffer). A wrong shape throws InvalidArgument
  /// and leaves the writer usable; an IoError (disk full...) discards the output, and so does
  /// an InvalidArgument for a second frame to a single .png/.pgm file. Also InvalidArgument
  /// after commit() or after a failure.
  virtual void write(AnyConstView frame) = 0;
  /// Header bytes for the frame written next, e.g. a camera's per-frame metadata kept from a
  /// raw input (SequenceReader::frame_header()). Raw writers with a RawHints::frame_header of
  /// exactly bytes.size() write them instead of zeros, for that one frame (the bytes are copied
  /// now); an empty span, and every other format, ignore it. A raw writer with a different
  /// non-zero header size throws InvalidArgument.
  virtual void set_frame_header(std::span<const unsigned char> bytes) { (void)bytes; }
  /// Finishes the file (npy: patches the frame count into the header), flushes it and renames
  /// the temporary into the final path (no fsync). A second call does nothing. For stdout it
  /// only flushes. Throws IoError, or InvalidArgument when the format needs a frame and none
  /// was written (TIFF, single PNG/PGM).
  virtual void commit() = 0;
};

/// Creates a sequence writer of width×height (each in 1..1<<20) frames of `type`; the format
/// comes from the path:
///  - "-": raw frames on stdout (no temporary; commit() flushes);
///  - a path ending in '/' or an existing directory: a folder of frame_000000.png, ... (8/16-bit
///    gray PNG); if the folder's own name ends in ".pgm" (e.g. "out.pgm/"), frame_000000.pgm, ...
///    (binary P5) instead. f32 is refused (InvalidArgument: use u16). An existing folder is
///    replaced at commit() only when it holds nothing but frame_NNNNNN.png/.pgm files;
///  - ".npy": (frames, h, w) in little-endian, or big-endian when hints.big_endian;
///  - ".tif"/".tiff": classic multi-page TIFF (< 4 GiB), uncompressed strips, 8/16-bit unsigned
///    or 32-bit IEEE float, little-endian or big-endian when hints.big_endian;
///  - ".png"/".pgm": a single image (exactly one frame);
///  - ".mp4"/".mkv": video through irnuc::video (hints.codec, hints.display; 30 frames/s);
///  - raw_write_extensions() (.raw .bin .dat .u8 .u16 .f32), or an existing device or FIFO:
///    headerless raw in little-endian (big-endian when hints.big_endian), with
///    hints.file_header zero bytes and hints.frame_header bytes before each frame (zeros, or
///    the bytes given by set_frame_header);
///  - any other extension (or none) is refused: InvalidArgument naming it and the known ones.
/// hints.display applies to 8/16-bit PNG, PGM, TIFF and video: O(W·H) more per frame.
/// hints.width/height/type are ignored (the arguments rule). Throws InvalidArgument (bad shape,
/// unknown extension, f32 to PNG/PGM, a display stretch for npy/raw/float, foreign files in the
/// destination folder, video not available) or IoError (cannot create the temporary).
std::unique_ptr<SequenceWriter> create_sequence(const std::string& path, int width, int height,
                                                PixelType type, const RawHints& hints = {});

/// Removes the temporaries of this process's unfinished writers that have a name (folders, and
/// files where O_TMPFILE is unavailable; an O_TMPFILE file vanishes with the process by
/// itself). Async-signal-safe: for a program's own SIGINT/SIGTERM handler. A writer whose
/// temporary was removed fails at commit().
void remove_unfinished_temporaries() noexcept;

/// Installs SIGINT, SIGTERM, SIGHUP and SIGPIPE handlers (not over an ignored signal) that call
/// remove_unfinished_temporaries() and then let the signal take its default action, so the
/// process still dies of it. For programs (the irnuc CLI calls it); the library itself never
/// touches signal handling. What a SIGKILL leaves is removed by the next writer into the same
/// folder (see TempPath in the sources: leftovers of dead processes are swept).
void remove_temporaries_on_signals();

/// A regular file written under a temporary (unnamed where the file system allows) and put in
/// place by commit(); never half-written at `path`. Not thread-safe.
class OutputFile {
 public:
  /// Creates the temporary beside `path`. Throws IoError.
  explicit OutputFile(const std::string& path);
  /// Discards the temporary unless commit() succeeded.
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  /// Appends n bytes (buffered). Throws IoError naming the path.
  void write(const void* data, std::size_t n);
  /// Hands the buffered bytes to the file (the temporary, or a device written directly) so a
  /// write error shows before anything is committed. Throws IoError naming the path.
  void flush();
  /// Flushes and renames/links into place; a second call does nothing. Throws IoError.
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes raw frames to an open stream (not closed; commit() flushes it), as for "-".
std::unique_ptr<SequenceWriter> create_raw_stream(std::FILE* out, int width, int height,
                                                  PixelType type, const RawHints& hints = {},
                                                  const std::string& name = "-");

/// Reads one still image as float: PNG (gray, or RGB/palette converted to gray), PGM (P5/P2),
/// the first page of a TIFF or the first frame of an npy. Values are the stored sample values
/// (no rescaling to 0..1). O(W·H). Throws InvalidArgument (other extension), IoError, DataError.
Frame<float> read_image(const std::string& path);

/// Saves a two-point calibration as an npy float32 array of shape (2, h, w): the gain plane then
/// the offset plane, through a temporary + rename. Throws InvalidArgument (empty or mismatched
/// planes) or IoError.
void save_calibration(const std::string& path, const Calibration& cal);

/// Loads a calibration written by save_calibration (float32 of either byte order, shape exactly
/// (2, h, w)). Throws DataError (wrong dtype, shape, truncated) or IoError.
Calibration load_calibration(const std::string& path);

/// Writes a corrector state (Corrector::save_state()) as an irnuc state file, through a
/// temporary + rename (a crash never leaves a half state). Format, version 1, little-endian:
/// "IRNUCST\n", u32 version, u32 width, u32 height, u64 frames seen, u32 n, n bytes of JSON
/// {"method", "params" (effective parameters), "blocks": [{"name", "type": f32|f64, "count"}]},
/// the blocks' values in that order, then the CRC-32 (IEEE) of all preceding bytes. Throws
/// IoError. O(state size).
void save_state_file(const std::string& path, const SavedState& s);

/// Reads a state file. Throws DataError naming the file for a bad magic, an unknown version, a
/// truncated or over-long file, a checksum mismatch or a non-finite value; IoError when it
/// cannot be read. O(state size).
SavedState load_state_file(const std::string& path);

/// True when `path` starts with the state file magic (never throws).
bool is_state_file(const std::string& path);

/// What a run's starting file holds: a saved state, or else a two-point calibration (a Kalman
/// method's warm start); exactly one is set.
struct StartFile {
  std::optional<SavedState> state;
  std::optional<Calibration> calibration;
};

/// Reads `path` with one open (its first bytes tell a state file from a calibration): errors as
/// load_state_file() for a file with the state magic, else as load_calibration(). O(file size).
StartFile load_start_file(const std::string& path);

}  // namespace irnuc
