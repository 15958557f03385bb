// SPDX-License-Identifier: Apache-2.0
// A run's method, parameters and starting state, resolved once (see run_request.hpp).
#include "irnuc/pipeline/run_request.hpp"

#include "irnuc/error.hpp"
#include "irnuc/io.hpp"

namespace irnuc {

namespace {

const MethodInfo* find_method(const std::string& name) {
  for (const auto& m : methods())
    if (m.name == name) return &m;
  return nullptr;
}

bool takes(const MethodInfo& m, const std::string& name) {
  for (const auto& p : m.params)
    if (p.name == name) return true;
  return false;
}

// "kalman,kalman-dg": the methods that take parameter `name`, in registry order.
std::string owners(const std::string& name) {
  std::string out;
  for (const auto& m : methods())
    if (takes(m, name)) out += (out.empty() ? "" : ",") + m.name;
  return out;
}

}  // namespace

ResolvedRun resolve_run(const RunRequest& r) {
  ResolvedRun out;
  out.wording = r.wording;
  out.state_path = r.state_in;
  if (!r.state_in.empty()) {
    if (r.calibration_start) {
      StartFile f = load_start_file(r.state_in);
      out.state = std::move(f.state);
      out.warm_start = std::move(f.calibration);
    } else {
      out.state = load_state_file(r.state_in);
    }
  }
  // With a saved state and no method asked for, the state's method runs.
  if (out.state && !r.method_given) {
    out.method = find_method(out.state->method);
    if (!out.method)
      throw DataError("the state is of an unknown method '" + out.state->method + "'",
                      {r.state_in});
  } else {
    out.method = &method(r.method);  // InvalidArgument naming the nearest method
  }
  const MethodInfo& m = *out.method;
  const auto spell = [&](const std::string& n) {
    return r.wording.param ? r.wording.param(n) : "--" + n;
  };
  const auto check = [&](const std::string& name) {
    if (takes(m, name)) return;
    const std::string who = owners(name);
    if (who.empty())
      throw InvalidArgument(spell(name) +
                            " is not a parameter of any method (`irnuc methods NAME` lists a "
                            "method's)");
    throw InvalidArgument(spell(name) + " does not apply to method " + m.name + " (it is a " + who +
                          " parameter)");
  };
  for (const auto& name : r.defaulted) check(name);
  for (const auto& [name, v] : r.params) {
    check(name);
    out.params[name] = v;
  }
  m.resolve(out.params);  // InvalidArgument for a value out of range or ignored
  if (out.state && r.method_given && out.state->method != m.name)
    throw DataError(
        "the state is of method " + out.state->method + ", " + r.wording.method + " " + m.name,
        {r.state_in});
  return out;
}

std::unique_ptr<Corrector> ResolvedRun::make_corrector(int width, int height,
                                                       const MethodContext& ctx) const {
  const std::string shape = std::to_string(width) + "x" + std::to_string(height);
  if (warm_start) {
    const Calibration& cal = *warm_start;
    if (cal.gain.width() != width || cal.gain.height() != height)
      throw DataError("the calibration is " + std::to_string(cal.gain.width()) + "x" +
                          std::to_string(cal.gain.height()) + ", " + wording.input + " is " + shape,
                      {state_path});
    auto c = irnuc::make_corrector(method->name, width, height, params, ctx);
    c->warm_start(cal);
    return c;
  }
  if (!state) return irnuc::make_corrector(method->name, width, height, params, ctx);
  const SavedState& s = *state;
  if (s.width != width || s.height != height)
    throw DataError("the state is for " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                        " frames, " + wording.input + " is " + shape,
                    {state_path});
  try {
    return restore_corrector(s, params, ctx);
  } catch (const DataError& e) {
    throw DataError(e.message(), {state_path});
  }
}

}  // namespace irnuc
