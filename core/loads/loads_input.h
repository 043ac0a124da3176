// The JSON forms of added loads and of a rider, beside a bicycle (read by core/input.h's
// read_bicycle, so every front end takes them):
//
//   "loads": [{"body": "rear", "shape": "point", "mass": 12, "position": [0.1, -0.9]},
//             {"body": "rear", "shape": "cuboid", "mass": 3, "sides": [0.3, 0.1, 0.2],
//              "position": [-0.1, 0.2, -0.6], "rotation": [0, 0.1, 0]},
//             {"body": "front", "shape": "cylinder", "mass": 2, "radius": 0.1, "length": 0.3,
//              "axis": "y", "position": [1.0, -0.8]}]
//   "rider": {"preset": "jason"}                       a rider of the BicycleParameters data set
//   "rider": {"yeadon_meas": "<YeadonMeas.txt text>", "yeadon_cfg": "<YeadonCFG.txt text>"}
//
// position is [x, z] or [x, y, z] in the benchmark frame (m, z down); rotation body-fixed x-y-z
// angles (rad) of the load's axes. A rider needs the bicycle's measured seat and handlebar
// (lcs, hbb, lsp, lst, lamst, whb, LhbR, LhbF): from the data set when the bicycle is one of its
// presets, else "measured" (the Measured.txt text) or "geometry" ({"lcs": ..., ...}) in the rider
// object. The rider's posture: "yeadon_cfg", else the rider's CFG file for this bicycle, else its
// first CFG file; "variant": "package" (default, the yeadon package's numbers) or "corrected"
// (docs/RIDERS.md). The rider is lumped into the rear frame first, then the loads are added.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/design.h"
#include "core/loads/loads.h"

namespace bikestab::loads {

inline constexpr std::size_t kMaxLoads = 64;

std::optional<Load> read_load(const nlohmann::json& v, const std::string& path, FieldErrors& errors);
std::optional<std::vector<Load>> read_loads(const nlohmann::json& v, const std::string& path, FieldErrors& errors);
nlohmann::json load_to_json(const Load& l);

// `b` (read from j without "rider" and "loads") with j's rider and loads applied.
std::optional<Bicycle> read_bicycle_additions(const nlohmann::json& j, const std::string& path, Bicycle b,
                                              FieldErrors& errors);

}  // namespace bikestab::loads
