// `irnuc convert`: copy a sequence (or a range of its frames) into another format or sample type.
#include <fmt/core.h>
#include <memory>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "correct_job.hpp"
#include "irnuc/error.hpp"

namespace irnuc::cli {
namespace {

struct ConvertArgs {
  std::string in, out, range, out_dtype;
  RawOptions raw;
  EncodeOptions encode;
};

void run(const ConvertArgs& a) {
  long long first = 0, last = -1;  // [first, last), -1 = to the end
  if (!a.range.empty()) {
    std::istringstream s(a.range);
    char colon = 0;
    if (!(s >> first >> colon) || colon != ':' || first < 0)
      throw InvalidArgument("--frames expects A:B (frames A to B-1, B may be empty), got '" +
                            a.range + "'");
    if (!(s >> last)) last = -1;
    if (last >= 0 && last <= first) throw InvalidArgument("--frames A:B needs B > A");
  }
  auto reader = open_sequence(a.in, a.raw.hints());
  const SequenceInfo& info = reader->info();
  RawHints out_hints = a.raw.hints();
  a.encode.apply(out_hints);
  // A stretch needs integer output: float input then defaults to u16.
  const PixelType t = !a.out_dtype.empty() ? parse_pixel_type(a.out_dtype)
                      : info.type == PixelType::f32 && a.encode.stretches() ? PixelType::u16
                                                                            : info.type;
  auto writer = create_sequence(a.out, info.width, info.height, t, out_hints);
  AnyConstView v;
  long long i = 0, written = 0;
  Progress prog("irnuc convert", info.frames);
  while ((last < 0 || i < last) && reader->next(v)) {
    if (i >= first) {
      writer->write(v);
      ++written;
    }
    prog.update(++i);
  }
  prog.finish();
  if (written == 0) throw DataError("no frames in the requested range", {a.in, first});
  writer->commit();
  fmt::print(stderr, "irnuc convert: {} frames -> {} ({})\n", written, a.out, pixel_type_name(t));
}

void add(CLI::App& app) {
  auto a = std::make_shared<ConvertArgs>();
  auto* c = app.add_subcommand(
      "convert", "copy a sequence, or a range of its frames, to another format or type");
  c->add_option("IN", a->in, "input sequence (any format irnuc reads, video included)")->required();
  c->add_option("-o,--output", a->out,
                "output sequence (.npy, .tif, .mp4/.mkv, .png/.pgm or folder/, raw "
                ".raw/.bin/.dat/.u8/.u16/.f32, -)")
      ->required();
  c->add_option("--frames", a->range, "frame range A:B (frames A..B-1; B empty = to the end)");
  c->add_option("--out-dtype", a->out_dtype, "output sample type (default: the input's)")
      ->check(CLI::IsMember({"u8", "u16", "f32"}));
  a->raw.add(c);
  a->encode.add(c);
  c->callback([a] { run(*a); });
}

CommandRegistrar reg(45, add);

}  // namespace
}  // namespace irnuc::cli
