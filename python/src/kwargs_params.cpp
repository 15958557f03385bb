// SPDX-License-Identifier: Apache-2.0
// Keyword arguments as parameter maps: the same tables as the CLI flags, in snake_case.
#include <cmath>

#include "bindings.hpp"

namespace irnuc::python {

const ParamSpec* find_spec(const std::vector<ParamSpec>& specs, const std::string& kebab) {
  for (const auto& s : specs)
    if (s.name == kebab) return &s;
  return nullptr;
}

py::object param_value(const ParamSpec* s, double v) {
  if (s && s->kind == ParamSpec::Kind::boolean) return py::bool_(v != 0);
  if (s && s->kind == ParamSpec::Kind::integer && std::isfinite(v))
    return py::int_(static_cast<long long>(v));
  return py::float_(v);
}

double param_number(const std::string& owner, const std::string& key, py::handle v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? 1.0 : 0.0;
  // Accepts int, float and NumPy scalars; strings are rejected rather than parsed, so that
  // Corrector(mask="7") is an error and not a silent conversion.
  if (py::isinstance<py::str>(v) || py::isinstance<py::bytes>(v) || !py::hasattr(v, "__float__"))
    throw py::value_error(owner + ": " + key + " must be a number, got " +
                          py::repr(v).cast<std::string>());
  return v.cast<double>();
}

std::string known_keywords(const std::vector<ParamSpec>& specs) {
  std::string s;
  for (const auto& p : specs) s += (s.empty() ? "" : ", ") + to_snake(p.name);
  return s.empty() ? "none" : s;
}

std::string with_keywords(std::string msg, const ParamMap& given) {
  for (const auto& [kebab, v] : given)
    if (kebab != to_snake(kebab) && msg.find(kebab) != std::string::npos)
      msg += " (keyword " + to_snake(kebab) + ")";
  return msg;
}

}  // namespace irnuc::python
