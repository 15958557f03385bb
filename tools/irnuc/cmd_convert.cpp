// SPDX-License-Identifier: Apache-2.0
// `irnuc convert`: copy a sequence (or a range of its frames) into another format or sample type.
#include <fmt/core.h>
#include <memory>
#include <sstream>

#include "cli_options.hpp"
#include "commands.hpp"
#include "irnuc/error.hpp"
#include "irnuc/memory_budget.hpp"
#include "irnuc/output_guard.hpp"
#include "irnuc/pipeline.hpp"
#include "progress.hpp"

namespace irnuc::cli {
namespace {

struct ConvertArgs {
  std::string in, out, out_dtype;
  FramesOption frames;
  RawOptions raw;
  EncodeOptions encode;
};

// "1 frame", "3 frames".
std::string frames_text(long long n) { return std::to_string(n) + (n == 1 ? " frame" : " frames"); }

// PNG/PGM images or a folder of them ("NAME.png" without a slash is a folder too).
bool single_frame_output(const std::string& path) {
  const FileFormat* f = file_format(path, /*writing=*/true);
  return !path.empty() && (path.back() == '/' || (f && f->single_frame));
}

void run(const ConvertArgs& a) {
  check_output_is_not_input(a.out, {a.in});
  const FrameRange fr = a.frames.range();
  auto reader = restrict_frames(open_sequence(a.in, a.raw.hints()), fr, a.in);
  const SequenceInfo& info = reader->info();
  check_output_holds(a.out, info.frames);
  RawHints out_hints = a.raw.hints();
  a.encode.apply(out_hints);
  // PNG/PGM are for image viewers, as in `irnuc correct`: stretched for viewing unless
  // --display says otherwise, 8 bits for an 8-bit input, else 16.
  const bool given_display = !a.encode.display.empty();
  out_hints.display = default_output_display(a.out, out_hints.display);
  const bool image = single_frame_output(a.out);
  const bool stretch = out_hints.display.mode == DisplayStretch::Mode::agc ||
                       out_hints.display.mode == DisplayStretch::Mode::fixed;
  const std::string rate_note = choose_output_rate(out_hints, info, a.out);
  // A stretch needs integer output: float input then defaults to u16.
  const PixelType t = !a.out_dtype.empty() ? parse_pixel_type(a.out_dtype)
                      : image              ? default_output_type(a.out, out_hints, info.type)
                      : info.type == PixelType::f32 && stretch ? PixelType::u16
                                                               : info.type;
  MemoryNeed need;
  need.add("reader", reader_buffer_bytes(info));
  need.add("writer", writer_buffer_bytes(a.out, info.width, info.height, t, out_hints));
  check_memory_budget(need, out_hints.max_memory, a.in, info.width, info.height);
  auto writer = create_sequence(a.out, info.width, info.height, t, out_hints);
  AnyConstView v;
  long long written = 0;
  Progress prog("irnuc convert", info.frames);
  while (reader->next(v)) {
    writer->set_frame_header(reader->frame_header());  // raw to raw keeps each frame's header
    writer->write(v);
    prog.update(++written);
  }
  prog.finish();
  if (written == 0) throw DataError("no frames in the requested range", {a.in, fr.first});
  writer->commit();
  if (!quiet()) {
    fmt::print(stderr, "irnuc convert: {} -> {} ({}{})\n", frames_text(written), a.out,
               pixel_type_name(t), stretch ? ", display-stretched" : "");
    if (image && stretch && !given_display)
      fmt::print(stderr,
                 "irnuc convert: -o {} writes {}-bit images display-stretched for viewing "
                 "(--display auto, the default for PNG/PGM, as in irnuc correct; --display none "
                 "copies the values)\n",
                 a.out, t == PixelType::u8 ? 8 : 16);
  }
  if (!rate_note.empty() && !quiet()) fmt::print(stderr, "irnuc convert: {}\n", rate_note);
}

void add(CLI::App& app) {
  auto a = std::make_shared<ConvertArgs>();
  auto* c = app.add_subcommand(
      "convert", "copy a sequence, or a range of its frames, to another format or type");
  c->add_option("IN", a->in, "input sequence (any format irnuc reads, video included)")->required();
  c->add_option("-o,--output", a->out, "output sequence: " + formats_text(/*writing=*/true))
      ->required();
  a->frames.add(c, "only these are copied");
  c->add_option("--out-dtype", a->out_dtype, "output sample type (default: the input's)")
      ->check(CLI::IsMember({"u8", "u16", "f32"}));
  a->raw.add(c);
  a->encode.add(c);
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(45, add);

}  // namespace
}  // namespace irnuc::cli
