// SPDX-License-Identifier: Apache-2.0
// Downstream use of an installed irnuc: build a corrector from the registry and run one frame;
// with video, enable irnuc::video (its FFmpeg link dependencies must resolve for a consumer);
// with irnuc::pipeline (the CMake build), correct a small npy file to another with one job.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/io.hpp"
#ifdef IRNUC_HAVE_VIDEO
#include "irnuc/video.hpp"
#endif
#ifdef IRNUC_CONSUMER_PIPELINE
#include "irnuc/pipeline.hpp"
#endif

#ifdef IRNUC_CONSUMER_PIPELINE
// Three flat 8×4 frames through run_correct_job: the summary must count them.
static bool pipeline_runs() {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("irnuc_consumer_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string in = (dir / "in.npy").string(), out = (dir / "out.npy").string();
  {
    auto w = irnuc::create_sequence(in, 8, 4, irnuc::PixelType::u16);
    std::vector<std::uint16_t> f(32, 1000);
    for (int k = 0; k < 3; ++k) w->write(irnuc::ConstView<std::uint16_t>(f.data(), 8, 4));
    w->commit();
  }
  irnuc::CorrectJob job;
  job.input = in;
  job.output = out;
  job.method = "kalman";
  job.params = {{"mask", 3}};
  const irnuc::CorrectSummary s = irnuc::run_correct_job(job, /*progress=*/false);
  const bool ok = s.frames == 3 && s.width == 8 && fs::exists(out);
  fs::remove_all(dir);
  std::printf("pipeline: %lld frames corrected\n", static_cast<long long>(s.frames));
  return ok;
}
#endif

int main() {
#ifdef IRNUC_HAVE_VIDEO
  irnuc::enable_video();
  if (!irnuc::video_enabled()) return 1;
#endif
#ifdef IRNUC_CONSUMER_PIPELINE
  if (!pipeline_runs()) return 1;
#endif
  auto c = irnuc::make_corrector("kalman", 8, 4, {{"mask", 3}});
  std::vector<std::uint16_t> in(32, 1000);
  std::vector<float> out(32);
  c->process(irnuc::ConstView<std::uint16_t>(in.data(), 8, 4),
             irnuc::FrameView<float>(out.data(), 8, 4));
  std::printf("%zu methods, out[0] = %g\n", irnuc::methods().size(), out[0]);
  return out[0] > 999.0f && out[0] < 1001.0f ? 0 : 1;
}
