// How sure a band is: the weave and capsize speeds with their standard deviations, from the
// standard deviations (or the covariance) of the 26 benchmark parameters (docs/BICYCLEPARAMETERS.md,
// "The uncertainty of the band").
//
//   first-order   var(v) = g^T Sigma g, g = dv/dp the analytic sensitivities of core/stability.h
//                 (implicit differentiation of the crossing condition, forward-mode AD)
//   monte-carlo   N samples p ~ Normal(p0, Sigma) (seeded std::mt19937_64; Sigma = V D V^T,
//                 p = p0 + V sqrt(D) z), each sample's exact band; the mean, the standard
//                 deviation and the 2.5, 50 and 97.5 percentiles of each speed. A sample that
//                 breaks a physical rule (core/parameters.h check()) is counted and skipped (after its pitch
//                 inertias IByy, IHyy, which do not enter the linearised equations, are moved into
//                 the interval a rigid body allows, as files::realise_pitch_inertias does); one
//                 without the speed (no weave or capsize crossing) is counted.
//
// Sigma is diag(std^2) unless a covariance is given (the measured bicycles give theirs). A bicycle
// with a rider or loads (ParamUncertainty::fixed_bodies): first order uses the combination's
// J Sigma J^T; Monte Carlo draws the bicycle's own parameters, combines the same fixed bodies, and
// takes the combination's deviation from its nominal about p (core/rider/combination_uncertainty.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/json_writer.h"
#include "core/param_uncertainty.h"
#include "core/stability.h"

namespace bikestab {

enum class UncertaintyMethod { first_order, monte_carlo };

struct UncertaintyOptions {
  UncertaintyMethod method = UncertaintyMethod::first_order;
  int samples = 10000;  // monte-carlo
  std::uint64_t seed = 1;
};

struct SpeedSpread {
  double value = 0;  // first-order: the nominal speed; monte-carlo: the samples' mean
  double std = 0;
  std::optional<double> p2_5, p50, p97_5;  // monte-carlo
  int samples = 0;                         // monte-carlo: samples that have this speed
};

struct BandUncertainty {
  UncertaintyOptions options;
  std::optional<SpeedSpread> weave_speed, capsize_speed;
  int skipped = 0;  // monte-carlo: samples breaking a physical rule
};

// `band` and `sens` are those of `p` (analyse_band).
BandUncertainty band_uncertainty(const Params& p, const Band& band, const Sensitivities& sens,
                                 const ParamUncertainty& u, const UncertaintyOptions& o);

// The "uncertainty" object of the band answer (keys sorted).
void write_json(JsonWriter& w, const BandUncertainty& u);

// {"method": "first-order"|"monte-carlo", "samples": N, "seed": S}: every broken rule names its
// field below `path`. samples in [100, limits::kMaxUncertaintySamples].
std::optional<UncertaintyOptions> read_uncertainty_options(const nlohmann::json& j, const std::string& path,
                                                           FieldErrors& errors);
// {"w": 0.002, ...}: standard deviations of benchmark parameters by name (absent ones 0), each
// finite and >= 0.
std::optional<Params> read_std_dev(const nlohmann::json& j, const std::string& path, FieldErrors& errors);

inline constexpr int kMaxUncertaintySamples = 1000000;

}  // namespace bikestab
