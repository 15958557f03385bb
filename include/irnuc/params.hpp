// SPDX-License-Identifier: Apache-2.0
// Self-describing method parameters: a table of (name, default, range, help) shared by the
// registry, the CLI's flags and help, the Python keyword arguments and report metadata.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace irnuc {

/// One parameter of a method. Names are kebab-case ("gain-sigma"); the CLI flag is "--NAME",
/// the Python keyword is NAME in snake_case.
struct ParamSpec {
  enum class Kind { real, integer, boolean };
  std::string name;
  Kind kind = Kind::real;
  /// Default value; empty when the default is derived from the data ("auto").
  std::optional<double> default_value;
  double min = 0;  ///< inclusive lower bound
  double max = 0;  ///< inclusive upper bound
  std::string help;
  /// For integers: the value must be odd (mask sizes).
  bool odd = false;
  /// Documents the "auto" rule when default_value is empty.
  std::string auto_rule;
  /// The parameter means the same for every method that has it (threads), so one flag may
  /// set it for several methods at once (compare).
  bool shared = false;
};

/// Parameter values given by name (kebab-case); absent names take their defaults.
using ParamMap = std::map<std::string, double>;

/// The value given for `name`, or empty when it is absent. O(log #params).
inline std::optional<double> find_param(const ParamMap& m, const std::string& name) {
  const auto it = m.find(name);
  if (it == m.end()) return std::nullopt;
  return it->second;
}

/// Validates `given` against `specs`: unknown names, out-of-range, non-integer or even values
/// throw irnuc::InvalidArgument naming the method, the parameter and the valid range.
/// Returns the complete map (defaults filled in; "auto" parameters left absent). O(#params).
ParamMap resolve_params(const std::string& method, const std::vector<ParamSpec>& specs,
                        const ParamMap& given);

/// Throws irnuc::InvalidArgument with `message` (kept out of line so this header needs no
/// error.hpp).
[[noreturn]] void throw_param_error(const std::string& message);

/// A parameter struct's table: each parameter declared once, bound to its field by member
/// pointer, with its range and help. Reading, writing, validation and the public ParamSpec list
/// (CLI flags, Python keywords, `--meta`, `irnuc methods`) are generic code over it. The
/// default of every parameter is the field's value in a default-constructed P (an unset
/// optional means "derived from the data", documented by its auto rule), so it too is stated
/// once, in the struct. Kinds follow the field types: int, std::optional<int>, long long and
/// std::uint64_t → integer, bool → boolean (0 or 1), double and std::optional<double> → real.
template <class P>
class ParamTable {
 public:
  /// Adds a parameter bound to `member` (of a type listed above, declared in P or in a base of
  /// P), valid in [min, max]. Returns *this for chaining. Cost: one default-constructed P.
  template <class T, class C>
  ParamTable& add(std::string name, T C::*member, double min, double max, std::string help,
                  std::string auto_rule = {}) {
    static_assert(std::is_base_of_v<C, P>, "ParamTable: the field is not a member of P");
    T P::*const field = member;
    static_assert(std::is_same_v<T, int> || std::is_same_v<T, bool> || std::is_same_v<T, double> ||
                      std::is_same_v<T, std::optional<double>> ||
                      std::is_same_v<T, std::optional<int>> || std::is_same_v<T, long long> ||
                      std::is_same_v<T, std::uint64_t>,
                  "ParamTable: unsupported field type");
    Entry e;
    e.spec.name = std::move(name);
    e.spec.min = min;
    e.spec.max = max;
    e.spec.help = std::move(help);
    e.spec.auto_rule = std::move(auto_rule);
    if constexpr (std::is_same_v<T, bool>)
      e.spec.kind = ParamSpec::Kind::boolean;
    else if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::optional<double>>)
      e.spec.kind = ParamSpec::Kind::real;
    else
      e.spec.kind = ParamSpec::Kind::integer;
    e.get = [field](const P& p) { return number(p.*field); };
    e.set = [field](P& p, double v) {
      if constexpr (std::is_same_v<T, bool>)
        p.*field = v != 0;
      else if constexpr (std::is_same_v<T, std::optional<int>>)
        p.*field = static_cast<int>(v);
      else if constexpr (std::is_same_v<T, std::optional<double>>)
        p.*field = v;
      else
        p.*field = static_cast<T>(v);
    };
    const P defaults = P();
    e.spec.default_value = e.get(defaults);
    entries_.push_back(std::move(e));
    specs_.push_back(entries_.back().spec);
    return *this;
  }
  /// Adds a boolean parameter (range 0..1).
  ParamTable& flag(std::string name, bool P::*field, std::string help) {
    return add(std::move(name), field, 0, 1, std::move(help));
  }
  /// The last added parameter must be odd (window sides).
  ParamTable& odd() {
    entries_.back().spec.odd = specs_.back().odd = true;
    return *this;
  }
  /// The last added parameter means the same in every method that has it (ParamSpec::shared).
  ParamTable& shared() {
    entries_.back().spec.shared = specs_.back().shared = true;
    return *this;
  }
  /// The last added parameter only has an effect when `used(p)` holds; giving it otherwise is
  /// refused, with "NAME has no effect WHY" (e.g. WHY = "unless four-neighbor = 0").
  ParamTable& used_if(std::function<bool(const P&)> used, std::string why) {
    entries_.back().used = std::move(used);
    entries_.back().unused_why = std::move(why);
    return *this;
  }
  /// The public descriptors, in declaration order.
  const std::vector<ParamSpec>& specs() const noexcept { return specs_; }

  /// Builds P from the parameters a caller gave (absent ones keep their defaults): unknown
  /// names, out-of-range, non-integer and even-for-odd values, and parameters that the
  /// resulting configuration does not use, throw irnuc::InvalidArgument naming `method`.
  /// `base` holds the fields that are not in the table (and the starting values).
  P read(const std::string& method, const ParamMap& given, P base = P()) const {
    resolve_params(method, specs_, given);
    P p = std::move(base);
    for (const auto& e : entries_)
      if (auto v = find_param(given, e.spec.name)) e.set(p, *v);
    for (const auto& e : entries_)
      if (e.used && given.count(e.spec.name) && !e.used(p))
        throw_param_error(method + ": " + e.spec.name + " has no effect " + e.unused_why);
    return p;
  }

  /// The values of `p` by name (unset optionals left out).
  ParamMap write(const P& p) const {
    ParamMap m;
    for (const auto& e : entries_)
      if (auto v = e.get(p)) m[e.spec.name] = *v;
    return m;
  }

  /// The values of `p` that differ from a default-constructed P's (what a caller set), by name.
  ParamMap changed(const P& p) const {
    ParamMap m = write(p);
    const ParamMap d = write(P());
    for (auto it = m.begin(); it != m.end();) {
      const auto j = d.find(it->first);
      if (j != d.end() && j->second == it->second)
        it = m.erase(it);
      else
        ++it;
    }
    return m;
  }

  /// Throws irnuc::InvalidArgument naming `method` if a value of `p` is out of its range.
  void validate(const std::string& method, const P& p) const {
    resolve_params(method, specs_, write(p));
  }

 private:
  struct Entry {
    ParamSpec spec;
    std::function<std::optional<double>(const P&)> get;
    std::function<void(P&, double)> set;
    std::function<bool(const P&)> used;
    std::string unused_why;
  };
  template <class T>
  static std::optional<double> number(const T& v) {
    if constexpr (std::is_same_v<T, bool>)
      return v ? 1.0 : 0.0;
    else if constexpr (std::is_same_v<T, std::optional<double>> ||
                       std::is_same_v<T, std::optional<int>>) {
      if (!v) return std::nullopt;
      return static_cast<double>(*v);
    } else
      return static_cast<double>(v);
  }
  std::vector<Entry> entries_;
  std::vector<ParamSpec> specs_;
};

/// Converts "gain-sigma" to "gain_sigma" and back.
std::string to_snake(const std::string& kebab);
std::string to_kebab(const std::string& snake);

}  // namespace irnuc
