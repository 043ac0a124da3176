// The BicycleParameters data set (data/bicycleparameters, compiled in): its riders' Yeadon files,
// its bicycles' Benchmark.txt and Measured.txt, and every rider+bicycle combination its CFG files
// name (<Rider><Bike>YeadonCFG.txt), which become presets "<bike>+<rider>" (browser+jason).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/design.h"
#include "core/files/bp_text.h"
#include "core/rider/placement.h"
#include "core/rider/yeadon.h"

namespace bikestab::rider {

// A file of the data set by its path below data/bicycleparameters ("riders/Jason/RawData/
// JasonYeadonMeas.txt"); nullopt when it is not there.
std::optional<std::string_view> dataset_text(std::string_view path);

// A rider of the data set by name, case-insensitive ("jason"): its measurements file.
struct DatasetRider {
  std::string name;       // "Jason"
  std::string meas_file;  // its path in the data set
  Measurements measurements;
  std::vector<std::pair<std::string, std::string>> cfg_files;  // bicycle name, CFG path
};
std::vector<std::string> dataset_riders();  // every rider with a YeadonMeas.txt
std::optional<DatasetRider> dataset_rider(std::string_view name);

// A measured bicycle of the data set by name, case-insensitive ("browser"): its seat geometry
// (Measured.txt) and its parameters (its Benchmark.txt, else computed from its Measured.txt).
struct DatasetBicycle {
  std::string name;  // "Browser"
  std::string measured_file;
  SeatGeometry geometry;
  std::string handlebar_field;  // "<Measured file>:<line>: LhbF", where an unreachable handlebar is reported
  std::optional<Params> benchmark;
  ParamUncertainty uncertainty;  // the file's: Benchmark.txt's +/- (independent), or Measured.txt's covariance
};
std::optional<DatasetBicycle> dataset_bicycle(std::string_view name);

struct RiderCombination {
  std::string bicycle, rider;  // "Browser", "Jason"
  std::string preset;          // "browser+jason"
};
std::vector<RiderCombination> dataset_combinations();

// The rider placed on the bicycle: `bicycle` is the bicycle's benchmark parameters (the rider's
// seat from `geometry`). Throws ValidationError naming `where` when it cannot be done.
Params rider_on_bicycle(const Params& bicycle, const SeatGeometry& geometry, const Measurements& m,
                        const Configuration& cfg, const std::string& where,
                        YeadonVariant variant = YeadonVariant::package);

// The presets of every combination (the bicycle's parameters as dataset_bicycle gives them), each
// with the uncertainty of the bicycle propagated through the combination (the rider exact, as
// BicycleParameters does: core/rider/combination_uncertainty.h).
std::vector<Bicycle> rider_presets();

}  // namespace bikestab::rider
