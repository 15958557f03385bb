// SPDX-License-Identifier: Apache-2.0
// Exceptions irnuc throws: bad arguments (std::invalid_argument) and bad data (std::runtime_error),
// each carrying the file path and frame index when they are known.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace irnuc {

/// Where an error happened: file path (may be empty) and frame index (-1 when not per frame).
struct ErrorContext {
  std::string path;
  std::int64_t frame = -1;
};

/// Formats "PATH: frame N: MESSAGE" leaving out the parts that are unknown.
std::string format_error(const ErrorContext& ctx, const std::string& message);

/// A parameter, option or shape that is not valid (bad usage: CLI exit status 1).
class InvalidArgument : public std::invalid_argument {
 public:
  explicit InvalidArgument(const std::string& message, ErrorContext ctx = {})
      : std::invalid_argument(format_error(ctx, message)),
        ctx_(std::move(ctx)),
        message_(message) {}
  const ErrorContext& context() const noexcept { return ctx_; }
  const std::string& message() const noexcept { return message_; }

 private:
  ErrorContext ctx_;
  std::string message_;
};

/// Input data that cannot be used: truncated, corrupt, mismatched (CLI exit status 2).
class DataError : public std::runtime_error {
 public:
  explicit DataError(const std::string& message, ErrorContext ctx = {})
      : std::runtime_error(format_error(ctx, message)), ctx_(std::move(ctx)), message_(message) {}
  const ErrorContext& context() const noexcept { return ctx_; }
  const std::string& message() const noexcept { return message_; }

 private:
  ErrorContext ctx_;
  std::string message_;
};

/// An operating-system level I/O failure (cannot open, cannot write, disk full): exit status 2.
class IoError : public DataError {
 public:
  using DataError::DataError;
};

}  // namespace irnuc
