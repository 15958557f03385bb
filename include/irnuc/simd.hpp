// SPDX-License-Identifier: Apache-2.0
// The SIMD instruction set the kernels dispatch to on this machine (for reports and benchmarks).
#pragma once

#include <string>

namespace irnuc {

/// Name of the Highway target the Kalman kernels run on here ("AVX3", "AVX2", "SSE4", …),
/// chosen at run time from the CPU. Cost: one dispatch lookup.
std::string simd_target();

}  // namespace irnuc
