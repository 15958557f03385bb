// SPDX-License-Identifier: Apache-2.0
// irnuc::pipeline, the public API of whole runs, file to file: the streaming pipeline
// (run_pipeline) and the jobs the CLI, the Python module and other front ends build as plain
// structs (no flag parsing): correct, compare, simulate, evaluate and bad-pixel maps.
// Link irnuc::pipeline (CMake: find_package(irnuc), target irnuc::pipeline).
//
// Common contract of the jobs: paths name files or folders any irnuc reader/writer takes
// (irnuc formats, irnuc/io.hpp); every output appears only when the whole run succeeded; bad
// input throws DataError/IoError naming the file and frame, bad options InvalidArgument. Memory
// is O(a few frames) whatever the sequence length (compare adds one metrics row per frame and
// method), time O(frames · width · height) times the method's per-pixel cost.
#pragma once

#include "irnuc/pipeline/bad_pixel_io.hpp"
#include "irnuc/pipeline/compare_job.hpp"
#include "irnuc/pipeline/compare_verdict.hpp"
#include "irnuc/pipeline/correct_job.hpp"
#include "irnuc/pipeline/evaluate.hpp"
#include "irnuc/pipeline/run_request.hpp"
#include "irnuc/pipeline/simulate_job.hpp"
#include "irnuc/pipeline/streaming.hpp"
