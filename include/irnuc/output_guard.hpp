// SPDX-License-Identifier: Apache-2.0
// Outputs that must never replace an input: the same file reached through another path (a
// symlink, an aliased folder, a hard link) is recognised by device and inode.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace irnuc {

/// Throws InvalidArgument naming both paths when `output` is the same file or folder as one of
/// `inputs` (same st_dev and st_ino, following symlinks), or when `output` is an existing
/// folder that holds one of them (a folder output replaces the whole folder). Empty paths and
/// "-" (stdin/stdout) are skipped; an output that does not exist yet is no input. O(#inputs)
/// stat calls.
void check_output_is_not_input(const std::string& output, const std::vector<std::string>& inputs);

/// Declares `paths` inputs of this process: from then on every output irnuc's writers create
/// (sequences, calibrations, maps, state files, CSV tables, sidecars: anything written through a
/// temporary renamed into place) is first checked with check_output_is_not_input against all
/// of them, so a command cannot overwrite what it reads whichever of its outputs names it.
/// Meant for the command line (a library user who means to overwrite an input declares
/// nothing); thread-safe; empty paths and "-" are ignored.
void protect_inputs(const std::vector<std::string>& paths);

/// check_output_is_not_input(output, every path given to protect_inputs). Throws
/// InvalidArgument naming both.
void check_output_is_not_protected(const std::string& output);

/// Where writers report what they found beside an output and left alone because it cannot be
/// proven irnuc's, e.g. a folder an older irnuc moved aside at a commit that died
/// (".NAME.tmp.PID.N.old"). Default: nowhere (a library stays silent); the CLI prints them.
/// Set it before writing starts (not synchronised with running writers).
void set_output_warning_handler(std::function<void(const std::string& message)> handler);

/// The file a write to `path` must replace: `path` itself, or, when `path` is a symbolic link
/// (even a dangling one), the file it finally points to, so that the link survives. At most 40
/// links are followed (then `path` is returned as is). No I/O beyond lstat/readlink.
std::string follow_output_link(const std::string& path);

}  // namespace irnuc
