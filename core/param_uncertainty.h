// The uncertainty of the 26 benchmark parameters: their standard deviations and, when known, their
// covariance (core/band_uncertainty.h propagates it to the band).
#pragma once

#include <Eigen/Core>
#include <optional>

#include "core/parameters.h"

namespace bikestab {

using ParamCovariance = Eigen::Matrix<double, 26, 26>;

struct ParamUncertainty {
  Params std;                                 // standard deviations, 0: exact
  std::optional<ParamCovariance> covariance;  // absent: independent parameters
  ParamCovariance matrix() const;             // the covariance, or diag(std^2)
};

}  // namespace bikestab
