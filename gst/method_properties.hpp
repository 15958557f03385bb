// SPDX-License-Identifier: Apache-2.0
// The element's method-parameter properties, generated from the methods' parameter tables.
#pragma once

#include <glib-object.h>

#include <string>
#include <vector>

#include "irnuc/params.hpp"

namespace irnuc_gst {

/// One GObject property per distinct parameter name over all registered methods.
struct ParamProp {
  std::string name;
  irnuc::ParamSpec::Kind kind = irnuc::ParamSpec::Kind::real;
  bool wide = false;      ///< an integer whose range exceeds gint: a gint64 property
  bool has_auto = false;  ///< some method derives it from the data: the value -1 asks for that
  /// Every method that has it declares it shared (ParamSpec::shared, e.g. threads): a running
  /// corrector takes a new value on a restore from its own state, so the element applies a
  /// change at the next frame and the property is controllable; the others are read when the
  /// stream starts.
  bool live = false;
  double default_value = 0;  ///< the first method's default (registry order), -1 for auto
};

/// Installs the parameter properties on `klass` with ids first_id, first_id + 1, … and returns
/// them in id order. Each property's range is the union of the ranges of the methods that have
/// the name (plus -1 when one derives it from the data), its blurb each method's help, range
/// and default (grouped where methods agree), so gst-inspect shows the tables' facts. GLib
/// refuses a value outside the union; the method's own range is checked when the stream starts.
/// O(methods × parameters²), once per process.
std::vector<ParamProp> install_param_properties(GObjectClass* klass, guint first_id);

/// Reads a parameter property's GValue as the tables' double (booleans 0/1).
double param_value(const ParamProp& pp, const GValue* value);
/// Stores a table double in a parameter property's GValue.
void set_param_value(const ParamProp& pp, double v, GValue* value);

}  // namespace irnuc_gst
