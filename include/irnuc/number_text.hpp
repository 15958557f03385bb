// SPDX-License-Identifier: Apache-2.0
// The one text form of a number in irnuc's messages, CSV files and help: the shortest decimal
// that reads back as the same value.
#pragma once

#include <string>

namespace irnuc {

/// Shortest decimal text that parses back to exactly `v` ("0.1", "700", "1e-06"); "nan", "inf"
/// and "-inf" for the non-finite values. The float overload is shortest for the float (0.1f
/// gives "0.1", not the double's 17 digits). No allocation beyond the returned string.
std::string format_number(double v);
std::string format_number(float v);

}  // namespace irnuc
