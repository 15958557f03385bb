// SPDX-License-Identifier: Apache-2.0
// Still images as sequences: folders of PNG/PGM frames and single images, read and written.
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>

#include "io_internal.hpp"

namespace irnuc::io_detail {

namespace {

bool is_frame_file_name(const std::string& name) {
  // Our own output: frame_<digits>.png / .pgm
  if (name.rfind("frame_", 0) != 0) return false;
  const std::string ext = lower_ext(name);
  if (ext != ".png" && ext != ".pgm") return false;
  const std::string digits = name.substr(6, name.size() - 6 - ext.size());
  return !digits.empty() &&
         std::all_of(digits.begin(), digits.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
}

class ImageFilesReader final : public SequenceReader {
 public:
  ImageFilesReader(std::vector<std::string> files, bool pgm, std::string format,
                   std::int64_t max_pixels)
      : files_(std::move(files)), pgm_(pgm), max_pixels_(max_pixels) {
    decode(0);
    info_ = {img_.width, img_.height, img_.type, static_cast<std::int64_t>(files_.size()),
             std::move(format)};
    have_first_ = true;
  }
  const SequenceInfo& info() const override { return info_; }
  bool next(AnyConstView& frame) override {
    if (index_ >= info_.frames) return false;
    if (!(index_ == 0 && have_first_)) {
      decode(index_);
      if (img_.width != info_.width || img_.height != info_.height || img_.type != info_.type)
        throw DataError("image is " + shape_str(img_.width, img_.height, img_.type) +
                            ", the first frame (" + files_[0] + ") is " +
                            shape_str(info_.width, info_.height, info_.type),
                        {files_[static_cast<std::size_t>(index_)], index_});
    }
    have_first_ = false;
    frame = img_.view();
    ++index_;
    return true;
  }

 private:
  void decode(std::int64_t k) {
    const std::string& f = files_[static_cast<std::size_t>(k)];
    if (pgm_)
      decode_pgm(f, img_, k);
    else
      decode_png(f, img_, k, max_pixels_);
  }
  std::vector<std::string> files_;
  bool pgm_;
  std::int64_t max_pixels_;
  ImageBuffer img_;
  SequenceInfo info_;
  bool have_first_ = false;
};

class ImageFilesWriter final : public WriterBase {
 public:
  ImageFilesWriter(const std::string& path, int w, int h, PixelType t, bool pgm, bool folder,
                   const DisplayStretch& display)
      : WriterBase(path, w, h, t, !kLittleHost), pgm_(pgm), folder_(folder) {
    const char* kind = pgm ? "PGM" : "PNG";
    if (t == PixelType::f32)
      throw InvalidArgument(std::string(kind) +
                                " cannot store float32 frames: write u16 "
                                "(rounded and clamped to 0..65535) or use .npy/.tiff for float",
                            {path});
    set_display(display);
    if (folder) {
      prepare_folder();
      tmp_.emplace(TempPath::directory(path));
    } else {
      int fd = -1;
      tmp_.emplace(TempPath::file(path, fd));
      ::close(fd);  // reopened as a stdio stream at the first frame
    }
  }
  ~ImageFilesWriter() override {
    if (!committed_) abandon();
  }

 protected:
  void put_frame(const unsigned char* bytes, std::int64_t index) override {
    std::string file;
    if (folder_) {
      std::string n = std::to_string(index);
      if (n.size() < 6) n.insert(0, 6 - n.size(), '0');
      file = tmp_->path() + "/frame_" + n + (pgm_ ? ".pgm" : ".png");
    } else {
      if (index > 0)
        throw InvalidArgument(std::string("a .") + (pgm_ ? "pgm" : "png") +
                                  " file holds one frame: give a folder path ending in '/' to "
                                  "write a sequence",
                              {path_, index});
      file = tmp_->path();
    }
    FilePtr f(std::fopen(file.c_str(), "wb"));
    if (!f) throw_os(path_, "cannot create '" + file + "'", errno, index);
    if (pgm_)
      encode_pgm(f.get(), path_, index, type_, bytes, width_, height_);
    else
      encode_png(f.get(), path_, index, type_, bytes, width_, height_);
    if (std::fclose(f.release()) != 0) throw_os(path_, "write failed", errno, index);
  }
  void finish(std::int64_t frames) override {
    if (!folder_ && frames == 0)
      throw InvalidArgument("no frame was written to a single-image file", {path_});
    tmp_->commit();
  }
  void abandon() noexcept override {
    if (tmp_) tmp_->discard();
  }

 private:
  // An existing folder is replaced at commit, so it must hold only frames we wrote before.
  void prepare_folder() {
    std::string dir = path_;
    while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
    struct stat st {};
    if (::stat(dir.c_str(), &st) != 0) return;
    if (!S_ISDIR(st.st_mode)) throw InvalidArgument("exists and is not a folder", {path_});
    DIR* d = ::opendir(dir.c_str());
    if (!d) throw_os(path_, "cannot list folder", errno);
    std::string foreign;
    while (const dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name == "." || name == "..") continue;
      if (!is_frame_file_name(name)) {
        foreign = name;
        break;
      }
    }
    ::closedir(d);
    if (!foreign.empty())
      throw InvalidArgument("the output folder holds '" + foreign +
                                "': irnuc replaces an existing folder only when it holds nothing "
                                "but frame_NNNNNN.png/.pgm files; choose a new or empty folder",
                            {path_});
  }

  bool pgm_, folder_;
  std::optional<TempPath> tmp_;
};

}  // namespace

// Why a folder entry named like a frame cannot be read as one ("" when it is a regular file).
std::string not_a_frame_file(const std::string& full) {
  struct stat st {};
  if (::stat(full.c_str(), &st) == 0) {
    if (S_ISREG(st.st_mode)) return "";
    return S_ISDIR(st.st_mode) ? "is a folder, not an image" : "is not a regular file";
  }
  const int e = errno;
  if (::lstat(full.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) return "is a dangling symbolic link";
  return std::string("cannot be read: ") + std::strerror(e);
}

std::unique_ptr<SequenceReader> open_image_folder(const std::string& path,
                                                  std::int64_t max_pixels) {
  DIR* d = ::opendir(path.c_str());
  if (!d) throw_os(path, "cannot list folder", errno);
  std::vector<std::string> png, pgm;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.empty() || name[0] == '.') continue;
    const std::string ext = lower_ext(name);
    if (ext != ".png" && ext != ".pgm" && ext != ".pnm") continue;
    std::string full = path;
    if (full.back() != '/') full += '/';
    full += name;
    // A frame that silently goes missing would shift every later frame: refuse instead.
    if (const std::string why = not_a_frame_file(full); !why.empty()) {
      ::closedir(d);
      throw DataError("'" + name + "' " + why +
                          ": a frame folder must hold only readable image files named *.png, "
                          "*.pgm or *.pnm",
                      {path});
    }
    (ext == ".png" ? png : pgm).push_back(std::move(full));
  }
  ::closedir(d);
  if (png.empty() && pgm.empty()) throw DataError("no .png or .pgm frames in this folder", {path});
  if (!png.empty() && !pgm.empty())
    throw DataError("mixed frame files (" + std::to_string(png.size()) + " PNG, " +
                        std::to_string(pgm.size()) + " PGM): keep one kind per folder",
                    {path});
  const bool is_pgm = !pgm.empty();
  auto& files = is_pgm ? pgm : png;
  std::sort(files.begin(), files.end(), natural_less);
  return std::make_unique<ImageFilesReader>(std::move(files), is_pgm,
                                            is_pgm ? "pgm-dir" : "png-dir", max_pixels);
}

std::unique_ptr<SequenceReader> open_single_image(const std::string& path,
                                                  std::int64_t max_pixels) {
  const bool pgm = lower_ext(path) != ".png";
  return std::make_unique<ImageFilesReader>(std::vector<std::string>{path}, pgm,
                                            pgm ? "pgm" : "png", max_pixels);
}

std::unique_ptr<SequenceWriter> create_image_folder(const std::string& path, int w, int h,
                                                    PixelType t, bool pgm,
                                                    const DisplayStretch& display) {
  return std::make_unique<ImageFilesWriter>(path, w, h, t, pgm, true, display);
}

std::unique_ptr<SequenceWriter> create_single_image(const std::string& path, int w, int h,
                                                    PixelType t, bool pgm,
                                                    const DisplayStretch& display) {
  return std::make_unique<ImageFilesWriter>(path, w, h, t, pgm, false, display);
}

}  // namespace irnuc::io_detail
