// SPDX-License-Identifier: Apache-2.0
// The memory budget of a run: what the machine lets this process use, what a run's readers,
// writers, rings and method will allocate, and the check made before the first frame.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "irnuc/io.hpp"

namespace irnuc {

/// The memory this process can use now, in bytes, and where the figure comes from: the smaller
/// of /proc/meminfo's MemAvailable and the headroom of its cgroup (v2 memory.max, v1
/// memory.limit_in_bytes, minus the usage that is not inactive file cache), ancestors included.
/// bytes = 0 when neither can be read (not Linux).
struct MachineMemory {
  std::uint64_t bytes = 0;
  std::string source;  ///< e.g. "MemAvailable", "the cgroup's memory.max"
};
MachineMemory machine_memory();

/// The same from the texts of /proc/meminfo and, when a limit is set, the cgroup's limit, usage
/// and memory.stat (empty strings: none), for tests.
MachineMemory machine_memory_from(const std::string& meminfo, const std::string& cgroup_limit,
                                  const std::string& cgroup_usage, const std::string& cgroup_stat,
                                  const std::string& cgroup_name);

/// The budget a run gets when none is given (RawHints::max_memory = 0): half of
/// machine_memory(), so two runs side by side still fit; 0 (no limit) when that is unknown.
std::uint64_t default_memory_budget();

/// "4G", "512M", "1.5GB", "2GiB", "300k", "1000000" (bytes), "auto" (0: the default); the
/// suffixes k, M, G, T are powers of 1024 with or without "B"/"iB". InvalidArgument otherwise.
std::uint64_t parse_byte_size(const std::string& text);

/// A byte count at a glance: "320 bytes", "12 kB", "3.1 MB", "410 MB", "2.4 GB" (powers of 1000).
std::string byte_size_text(double bytes);

/// What a run will allocate, part by part ("method kalman-robust", "pipeline rings", ...).
struct MemoryNeed {
  std::vector<std::pair<std::string, std::uint64_t>> parts;
  void add(std::string what, std::uint64_t bytes) { parts.emplace_back(std::move(what), bytes); }
  std::uint64_t total() const;
};

/// Refuses a run whose need is above the budget `max_memory` (0: default_memory_budget()),
/// before anything frame-sized is allocated: DataError naming `path`, saying what the
/// width×height frames need part by part, the budget and where it comes from, and how to raise
/// it (--max-memory, Python max_memory=, the GStreamer element's max-memory). O(1) besides
/// reading /proc/meminfo and the cgroup files once.
void check_memory_budget(const MemoryNeed& need, std::uint64_t max_memory, const std::string& path,
                         int width, int height);

/// What a reader of `info` holds while it reads, bytes: its decode buffers (a video decoder's
/// reference frames), else one frame of its sample type (a mapped file's pages count too).
std::uint64_t reader_buffer_bytes(const SequenceInfo& info);

/// What a writer made by create_sequence(path, width, height, type, hints) holds, bytes: its
/// conversion and display buffers, and for video the encoder's frames (x264's look-ahead,
/// FFV1's slice contexts), as measured for docs/formats (the README's memory note).
std::uint64_t writer_buffer_bytes(const std::string& path, int width, int height, PixelType type,
                                  const RawHints& hints);

}  // namespace irnuc
