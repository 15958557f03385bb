// SPDX-License-Identifier: Apache-2.0
// Internal: each method's registry entry, defined in the method's own source file.
#pragma once

#include "irnuc/corrector.hpp"

namespace irnuc::detail {

MethodInfo kalman_robust_method();  // kalman_robust.cpp
MethodInfo kalman_method();         // kalman.cpp
MethodInfo kalman_dg_method();      // kalman_dg.cpp
MethodInfo two_point_method();      // two_point.cpp
MethodInfo cs_method();             // rival_cs.cpp
MethodInfo lms_method();            // rival_lms.cpp
MethodInfo gated_lms_method();      // rival_lms.cpp
MethodInfo highpass_method();       // rival_highpass.cpp
MethodInfo kalman_mr_method();      // kalman_mr.cpp

}  // namespace irnuc::detail
