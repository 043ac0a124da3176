// The input boundary of the simulation results (docs/SIMULATION.md): the fields of a simulation
// request, of an accelerations request and of a time series for the eigenvalue fit, read with
// field paths like every reader of core/input.h. The CLI builds the same JSON from its flags,
// the API reads it from the body, so both apply the same rules (limits in core/limits.h).
//
// Simulation fields (all optional except "speed"):
//   "speed": 4.6                         m/s, check_speed
//   "setting": "free-rolling" | "constant-speed"
//   "initial": {"roll", "steer", "roll_rate", "steer_rate"}   rad, rad/s; |roll| < roll_limit,
//                                        |steer| <= pi/2, |rates| <= 50 rad/s
//   "push": {"steer_torque": PROFILE, "lateral_force": PROFILE, "point": {"x": m, "z": m}}
//     PROFILE = {"shape": "constant" | "step" | "pulse", "magnitude": N m or N,
//                "start": s (step, pulse), "length": s (pulse)}; |torque| <= 1000 N m,
//                |force| <= 10000 N; the point in benchmark axes from the rear contact
//   "duration": s (0, 30]; "interval": s >= 0.001, at most 10,001 samples;
//   "tolerance": [1e-12, 1e-4]; "roll_limit": rad (0, 1.5]; "linear": bool
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/parameters.h"
#include "core/simulation/fit.h"
#include "core/simulation/simulate.h"

namespace bikestab {

// The simulation fields of `j` (an object; other keys are the caller's to check). Each rule
// broken goes to `errors` on its path under `path`.
std::optional<simulation::Request> read_simulation(const nlohmann::json& j, const std::string& path,
                                                   FieldErrors& errors);
// The keys read_simulation knows (for read_object's list of optional keys).
inline constexpr std::string_view kSimulationKeys[] = {"setting",  "initial",   "push",       "duration",
                                                       "interval", "tolerance", "roll_limit", "linear"};

// The state of an accelerations request: "speed" and "initial" as above, "setting",
// "steer_torque" (N m).
struct AccelerationsRequest {
  simulation::Initial state;
  simulation::Setting setting = simulation::Setting::free_rolling;
  double steer_torque = 0;
};
std::optional<AccelerationsRequest> read_accelerations(const nlohmann::json& j, const std::string& path,
                                                       FieldErrors& errors);

// A time series as CSV text: a header naming the columns, "time" and at least one channel of
// roll, roll_rate, steer, steer_rate, yaw_rate (their units rad, rad/s), optionally "speed"
// (m/s; its mean is where the model's eigenvalues are compared). At most limits::kMaxFitSamples
// rows; every cell a finite number; times equally spaced. Errors on `field` ("csv", "line 7").
struct TimeSeries {
  simulation::FitInput fit;
  std::vector<std::string> channel_names;
  std::vector<double> speed;  // empty when the CSV has no speed column
};
std::optional<TimeSeries> read_time_series_csv(std::string_view text, const std::string& field, FieldErrors& errors);

}  // namespace bikestab
