// SPDX-License-Identifier: Apache-2.0
// The one place a run's method, parameters and starting state are resolved, for every front end.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "irnuc/corrector.hpp"
#include "irnuc/state.hpp"
#include "irnuc/two_point.hpp"

namespace irnuc {

/// How a front end names what its user gave, so the resolver's messages speak its language.
struct RunWording {
  /// A parameter as the user spelled it; null: "--NAME" (the CLI's flag).
  std::function<std::string(const std::string& name)> param;
  /// Says where the method came from, before its name: "the state is of method A, <method> B".
  std::string method = "--method asks for";
  std::string input = "the input";  ///< what the frames come from, in shape messages
};

/// What a front end asks of a run before anything is resolved. Add a field here (and read it in
/// resolve_run) for a new cross-front-end option.
struct RunRequest {
  std::string method = default_method_name();  ///< a registry name; used unless a state decides
  bool method_given = false;  ///< `method` was asked for: a state of another one is refused
  /// The parameters given, by name. A front end with one option per name for every method (CLI
  /// flags, element properties) passes all it was given: those the run's method does not take
  /// are refused, naming the methods that do.
  ParamMap params;
  /// Parameters named but left to their default or data-derived value (a Python keyword None,
  /// an element property set to auto): checked to be the method's as `params` are, not passed.
  std::vector<std::string> defaulted;
  /// A .irnuc state to continue from (its method runs unless method_given), or a calibration
  /// (.npy) to warm-start a Kalman method; "" = a fresh start.
  std::string state_in;
  bool calibration_start = true;  ///< state_in may be a calibration (false: it must be a state)
  RunWording wording;
};

/// A request resolved: the method that runs, its checked parameters and the state read once.
struct ResolvedRun {
  const MethodInfo* method = nullptr;     ///< never null after resolve_run()
  ParamMap params;                        ///< the given parameters, checked by the method's table
  std::string state_path;                 ///< request.state_in
  std::optional<SavedState> state;        ///< the saved state read from state_path, if any
  std::optional<Calibration> warm_start;  ///< the calibration read from state_path, if any
  RunWording wording;

  /// Frames the saved state has seen (0 without one).
  long long frames_seen() const { return state ? state->frames : 0; }
  /// The corrector for width × height frames: restored from the state (checked against the
  /// shape and parameters), warm-started from the calibration, or fresh. DataError naming the
  /// state file when it does not fit. O(state size).
  std::unique_ptr<Corrector> make_corrector(int width, int height,
                                            const MethodContext& ctx = {}) const;
};

/// Resolves `r`: reads state_in (one open of the file), takes the method from a state when none
/// was given (DataError naming the file for an unknown one or a conflict with method_given),
/// keeps the given parameters the method takes and checks them (InvalidArgument naming a
/// parameter the method does not take and the methods that do). O(state size).
ResolvedRun resolve_run(const RunRequest& r);

}  // namespace irnuc
