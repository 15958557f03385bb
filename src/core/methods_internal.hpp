// SPDX-License-Identifier: Apache-2.0
// Internal: the list of registered methods. Each method's file ends with IRNUC_REGISTER_METHOD
// (method_def.hpp), which defines detail::ID_method(); registering it is one X(ID) line here.
#pragma once

#include "irnuc/corrector.hpp"

// Display order of methods(): the default, the paper's filter and its other variants,
// calibration, then the rivals.
#define IRNUC_METHODS(X) \
  X(kalman_robust)       \
  X(kalman)              \
  X(kalman_dg)           \
  X(two_point)           \
  X(cs)                  \
  X(lms)                 \
  X(gated_lms)           \
  X(highpass)

namespace irnuc::detail {

#define IRNUC_METHOD_DECLARE(id) MethodInfo id##_method();
IRNUC_METHODS(IRNUC_METHOD_DECLARE)
#undef IRNUC_METHOD_DECLARE

}  // namespace irnuc::detail
