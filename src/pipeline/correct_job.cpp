// SPDX-License-Identifier: Apache-2.0
// File-to-file correction run (see correct_job.hpp).
#include "irnuc/pipeline/correct_job.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "irnuc/error.hpp"
#include "irnuc/first_frame.hpp"
#include "irnuc/memory_budget.hpp"
#include "irnuc/number_text.hpp"
#include "irnuc/output_guard.hpp"
#include "irnuc/pipeline/bad_pixel_io.hpp"
#include "irnuc/pipeline/streaming.hpp"
#include "irnuc/two_point.hpp"
#include "job_output.hpp"

namespace irnuc {

// Frames in flight per ring of the correction pipeline.
constexpr int kCorrectDepth = 4;

// PNG/PGM images or a folder of them ("NAME.png" without a slash is a folder too).
static bool image_output(const std::string& path) {
  const FileFormat* f = file_format(path, /*writing=*/true);
  return !path.empty() && (path.back() == '/' || (f && f->single_frame));
}

PixelType default_output_type(const std::string& path, const RawHints& hints, PixelType input) {
  const FileFormat* f = file_format(path, /*writing=*/true);
  const bool stretch = hints.display.mode == DisplayStretch::Mode::fixed ||
                       hints.display.mode == DisplayStretch::Mode::agc;
  // An image viewer shows 8-bit values 28..219 in a 16-bit PNG as black: keep the input's depth.
  if (image_output(path)) return input == PixelType::u8 ? PixelType::u8 : PixelType::u16;
  return (f && !f->floats) || stretch ? PixelType::u16 : PixelType::f32;
}

DisplayStretch default_output_display(const std::string& path, const DisplayStretch& given) {
  if (given.mode != DisplayStretch::Mode::preset || !image_output(path)) return given;
  DisplayStretch d;
  d.mode = DisplayStretch::Mode::agc;
  return d;
}

// "1 frame", "3 frames".
static std::string frames_text(std::int64_t n) {
  return std::to_string(n) + (n == 1 ? " frame" : " frames");
}

// The note for an output type or stretch the user did not ask for, or "". PNG/PGM are for
// image viewers: the raw DN of a 14-bit camera (about 3000 of 65535) show black, so they are
// stretched unless --display says otherwise. TIFF stays a data format (float32, the values as
// they are): ImageJ/Fiji, tifffile and GDAL measure it, and a stretch would silently change the
// numbers; the note says how to get a viewable one.
static std::string output_type_note(const std::string& path, PixelType t, PixelType input,
                                    bool stretch, bool display_given, bool dtype_given,
                                    const SequenceInfo& info, std::int64_t frames) {
  if (image_output(path)) {
    if (display_given && dtype_given) return "";
    const std::string bits = t == PixelType::u8 ? "8" : "16";
    if (stretch && !display_given)
      return "-o " + path + " writes " + bits +
             "-bit images display-stretched for viewing (--display auto, the default for "
             "PNG/PGM; --display none writes the corrected values; --out-dtype u8/u16 sets the "
             "depth)";
    return "-o " + path + " writes " + bits + "-bit images" +
           (stretch ? ", display-stretched" : "") +
           (t == input ? ", the input's sample type" : "") +
           (stretch ? "" : ": the corrected values rounded and clamped, not stretched") +
           " (--display auto stretches them for viewing; --out-dtype u8/u16 sets the depth)";
  }
  if (dtype_given || t != PixelType::f32) return "";
  const FileFormat* f = file_format(path, /*writing=*/true);
  if (f && f->name == "tiff")
    return "-o " + path +
           " writes float32 TIFF, the corrected values as they are (TIFF is kept a data "
           "format; most image viewers cannot show float32: --out-dtype u16 --display auto "
           "writes a viewable 16-bit TIFF)";
  if (input == PixelType::f32) return "";
  std::string size;
  if (frames > 0)
    size = ": " + byte_size_text(4.0 * static_cast<double>(frames) * info.width * info.height) +
           " for " + frames_text(frames);
  return "-o " + path + " writes float32 (4 bytes a sample, the input has " +
         std::to_string(pixel_size(input)) + size + "); --out-dtype " + pixel_type_name(input) +
         " rounds to the input's type";
}

void check_output_holds(const std::string& path, std::int64_t frames) {
  const FileFormat* f = file_format(path, /*writing=*/true);
  if (!f || !f->single_frame || frames <= 1 || path.back() == '/') return;
  throw InvalidArgument("a " + file_extension(path) +
                            " file holds one frame and the run would write " +
                            std::to_string(frames) + ": give a folder path ending in '/' (e.g. " +
                            path.substr(0, path.size() - file_extension(path).size()) +
                            "/) for a sequence, or --frames A:A+1 for one frame",
                        {path});
}

void check_raw_shape_hints(const std::string& path, const SequenceInfo& info,
                           const RawHints& hints) {
  if (info.format == "raw" || info.format == "stream" || info.format == "stdin") return;
  // A self-describing file states its own shape and the raw flags cannot change it. One that
  // contradicts them is refused rather than ignored: whoever typed --width 161 believes the
  // frames are 161 wide, and a run on 640-wide frames would not be the one they asked for.
  const bool w = hints.width > 0 && hints.width != info.width;
  const bool h = hints.height > 0 && hints.height != info.height;
  if (!w && !h) return;
  std::string given;
  if (w) given += "--width " + std::to_string(hints.width);
  if (h) given += std::string(w ? " " : "") + "--height " + std::to_string(hints.height);
  throw InvalidArgument(given + " contradicts the file: it is " + info.format + " of " +
                            std::to_string(info.width) + "x" + std::to_string(info.height) +
                            " frames, as its own header states (--width/--height describe raw "
                            "input only: drop them, or give a raw file a raw extension such as "
                            ".raw)",
                        {path});
}

MemoryNeed correct_job_need(const CorrectJob& job, const ResolvedRun& run, const SequenceInfo& info,
                            bool views_persist) {
  const int w = info.width, h = info.height;
  const std::uint64_t n = static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h);
  MemoryNeed need;
  need.add("method " + run.method->name, run.method->working_bytes(w, h, run.params));
  need.add("pipeline rings", pipeline_ring_bytes(w, h, kCorrectDepth, views_persist));
  need.add("reader", reader_buffer_bytes(info));
  if (!job.output.empty())
    need.add("writer", writer_buffer_bytes(job.output, w, h, PixelType::f32, job.hints));
  if (!job.calibration_path.empty()) need.add("calibration", n * 2 * sizeof(float));
  if (!job.bad_pixels_path.empty()) need.add("bad-pixel map", n * 2);
  return need;
}

CorrectSummary run_correct_job(const CorrectJob& job, bool progress) {
  // No output may replace an input; resuming a state in place (--state-in S --state-out S) is
  // the one exception, the state being read whole first.
  const std::vector<std::string> inputs = {job.input, job.calibration_path, job.bad_pixels_path};
  for (const std::string* out : {&job.output, &job.stats_path, &job.meta_path, &job.state_out}) {
    check_output_is_not_input(*out, inputs);
    if (out != &job.state_out) check_output_is_not_input(*out, {job.state_in});
  }
  // The method, its parameters and the state: resolved here, the state file read once.
  ResolvedRun run = resolve_run(job);
  const MethodInfo& mi = *run.method;
  const FrameRange& fr = job.frames;
  // From frame 0 the filter learns from the frames before the range; only the range is output.
  FrameRange read = job.start_at_range || fr.first == 0 ? fr : FrameRange{0, fr.last};
  // A saved state of this sequence has seen its first N frames: a range from N on resumes
  // there (the frames before are not fed again, so the run equals one long run); a range that
  // starts inside them would feed them twice.
  if (!fr.whole() && !job.start_at_range && run.state) {
    const long long seen = run.frames_seen();
    if (fr.first < seen)
      throw InvalidArgument("--frames " + fr.text() + " starts at frame " +
                            std::to_string(fr.first) + ", but the state " + job.state_in +
                            " has already seen frames 0.." + std::to_string(seen - 1) +
                            ": resume with --frames " + std::to_string(seen) +
                            ": (or a later start), or give --start-at-range to feed frames " +
                            std::to_string(fr.first) + ".. into the state again");
    read = FrameRange{seen, fr.last};
  }
  // The whole job's time starts here: a method's set-up is part of what a user waits for.
  const auto job_start = std::chrono::steady_clock::now();
  auto base = open_sequence(job.input, job.hints);
  check_raw_shape_hints(job.input, base->info(), job.hints);
  const std::int64_t all_frames = base->info().frames;
  if (all_frames == 0) throw DataError("the input holds no frames", {job.input, -1});
  if (all_frames >= 0 && fr.first >= all_frames)
    throw DataError("--frames " + fr.text() + " selects no frame: the sequence holds " +
                        frames_text(all_frames),
                    {job.input, -1});
  check_memory_budget(correct_job_need(job, run, base->info(), base->views_persist()),
                      job.hints.max_memory, job.input, base->info().width, base->info().height);
  // The first frame is read before the corrector and the pipeline allocate anything of the
  // declared frame size: a tiny file declaring a huge frame ends here.
  auto reader = read_first_frame(restrict_frames(std::move(base), read, job.input), job.input);
  const SequenceInfo info = reader->info();
  std::optional<Calibration> cal;
  if (!job.calibration_path.empty()) cal = load_calibration(job.calibration_path);
  MethodContext ctx;
  ctx.calibration = cal ? &*cal : nullptr;
  ctx.probe_x = job.probe_x;
  ctx.probe_y = job.probe_y;
  const auto setup_start = std::chrono::steady_clock::now();
  auto corrector = run.make_corrector(info.width, info.height, ctx);
  const double setup_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - setup_start).count();
  run.state.reset();  // the corrector holds its own copy: not kept twice for the whole run
  run.warm_start.reset();
  std::vector<std::string> notes;
  if (!job.bad_pixels_path.empty()) {
    const auto map = load_bad_pixel_map(job.bad_pixels_path, info.width, info.height);
    try {
      corrector->set_bad_pixels(map.view());
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(e.message(), {job.bad_pixels_path});
    }
    if (auto n = bad_pixel_map_note(job.bad_pixels_path, corrector->static_bad_pixels(),
                                    static_cast<long long>(map.pixels()));
        !n.empty())
      notes.push_back(std::move(n));
  }

  std::unique_ptr<SequenceWriter> writer;
  std::string rate_note;
  if (!job.output.empty()) {
    check_output_holds(job.output, info.frames < 0 ? -1 : info.frames - (fr.first - read.first));
    RawHints out_hints = job.hints;
    out_hints.display = default_output_display(job.output, job.hints.display);
    const PixelType t = job.out_dtype.empty()
                            ? default_output_type(job.output, out_hints, info.type)
                            : parse_pixel_type(job.out_dtype);
    if (job.output != "-")
      notes.push_back(output_type_note(
          job.output, t, info.type,
          out_hints.display.mode != DisplayStretch::Mode::preset &&
              out_hints.display.mode != DisplayStretch::Mode::none,
          job.hints.display.mode != DisplayStretch::Mode::preset, !job.out_dtype.empty(), info,
          info.frames < 0 ? -1 : info.frames - (fr.first - read.first)));
    rate_note = choose_output_rate(out_hints, info, job.output);
    writer = create_sequence(job.output, info.width, info.height, t, out_hints);
  }
  std::unique_ptr<AtomicTextFile> stats;
  const bool probe = job.probe_x >= 0;
  // The columns are the ones the method declares, so a method's own values reach the CSV and
  // no column is NaN for want of a meaning.
  const MethodInfo& info_m = method(corrector->name());
  const std::vector<DiagnosticSpec> columns = reported_diagnostics(info_m, probe);
  DiagnosticNotes diag_notes(info_m);
  if (!job.stats_path.empty()) {
    stats = std::make_unique<AtomicTextFile>(job.stats_path);
    stats->out() << "frame";
    for (const auto& c : columns) stats->out() << ',' << c.column();
    stats->out() << "\n";
  }
  Progress prog("irnuc " + mi.name, info.frames < 0 ? -1 : read.first + info.frames);
  const PipelineResult r = run_pipeline(
      *reader, *corrector, writer.get(),
      [&](std::int64_t i, AnyConstView, ConstView<float>, const Corrector& c) {
        const Diagnostics d = c.diagnostics();
        diag_notes.add(c.frames() - 1, d);
        if (stats) {
          auto& o = stats->out();
          o << i;
          for (const auto& col : columns) o << ',' << format_number(d.get(col.name));
          o << '\n';
        }
        if (progress) prog.update(i + 1);
      },
      job.input, kCorrectDepth, PipelineFrames{read.first, fr.first});
  const double job_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - job_start).count();
  prog.finish();
  if (r.frames == 0) throw DataError("the input holds no frames", {job.input, -1});
  if (r.emitted == 0)
    throw DataError(
        "--frames " + fr.text() + " selects no frame: the sequence holds " + frames_text(r.frames),
        {job.input, -1});

  CorrectSummary s;
  s.method = mi.name;
  s.frames = r.emitted;
  s.corrected = r.frames;
  for (auto& n : notes)
    if (!n.empty()) s.notes.push_back(std::move(n));
  for (auto& n : diag_notes.notes()) s.notes.push_back(std::move(n));
  s.width = info.width;
  s.height = info.height;
  s.seconds = job_seconds;
  s.setup_seconds = setup_seconds;
  s.correct_seconds = r.correct_seconds;
  s.mpix_per_s = static_cast<double>(r.frames) * info.width * info.height / job_seconds / 1e6;
  s.effective_params = corrector->effective_params();
  s.rate_note = rate_note;

  std::unique_ptr<AtomicTextFile> meta;
  if (!job.meta_path.empty()) {
    nlohmann::json j;
    j["method"] = mi.name;
    j["citation"] = mi.citation;
    for (const auto& [k, v] : s.effective_params) j["params"][k] = v;
    for (const auto& p : mi.params) {
      nlohmann::json d;
      d["help"] = p.help;
      d["min"] = p.min;
      d["max"] = p.max;
      if (p.default_value)
        d["default"] = *p.default_value;
      else
        d["default"] = "auto: " + p.auto_rule;
      d["given"] = run.params.count(p.name) > 0;
      j["param_table"][p.name] = d;
    }
    j["input"] = {{"path", job.input},
                  {"format", info.format},
                  {"width", info.width},
                  {"height", info.height},
                  {"dtype", pixel_type_name(info.type)},
                  {"frames", r.frames}};
    j["frames"] = {{"range", fr.text()},
                   {"first", fr.first},
                   {"output", r.emitted},
                   {"corrected", r.frames},
                   {"start_at_range", job.start_at_range}};
    j["output"] = job.output;
    j["seconds"] = s.seconds;
    j["setup_seconds"] = s.setup_seconds;
    j["correct_seconds"] = r.correct_seconds;
    j["mpix_per_s"] = s.mpix_per_s;
    if (job.probe_x >= 0) j["probe"] = {job.probe_x, job.probe_y};
    if (!job.bad_pixels_path.empty())
      j["bad_pixels"] = {{"map", job.bad_pixels_path}, {"pixels", corrector->static_bad_pixels()}};
    meta = std::make_unique<AtomicTextFile>(job.meta_path);
    meta->out() << j.dump(2) << "\n";
  }
  // Every sidecar's text reaches its file (a full disk, /dev/full) before any output is
  // committed: a failing sidecar leaves no output behind.
  if (stats) stats->flush();
  if (meta) meta->flush();
  // The state is renamed into place before the other outputs are committed.
  if (!job.state_out.empty()) save_state_file(job.state_out, corrector->save_state());
  // Commit only after every stage succeeded: a failed run leaves none of its outputs behind.
  if (writer) writer->commit();
  if (stats) stats->commit();
  if (meta) meta->commit();
  return s;
}

}  // namespace irnuc
