// The uncertainty of the 26 benchmark parameters: their standard deviations and, when known, their
// covariance (core/band_uncertainty.h propagates it to the band).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "core/loads/rigid_body.h"
#include "core/parameters.h"

namespace bikestab {

using ParamCovariance = Eigen::Matrix<double, 26, 26>;

// Parameters that are a bicycle's own with rigid bodies fixed to its frames (a rider placed at the
// bicycle's nominal geometry, added loads; core/rider/combination_uncertainty.h): the uncertain
// numbers are the bicycle's, the bodies are exact. Monte Carlo draws the bicycle's parameters and
// combines the same bodies into every sample.
struct FixedBodies {
  Params bicycle;                               // the bicycle's own parameters
  ParamCovariance covariance;                   // their covariance
  std::optional<loads::RigidBody> rear, front;  // combined into B and H
};

struct ParamUncertainty {
  Params std;                                 // standard deviations, 0: exact
  std::optional<ParamCovariance> covariance;  // absent: independent parameters
  ParamCovariance matrix() const;             // the covariance, or diag(std^2)
  // Set when the parameters are a bicycle with fixed bodies: `std` and `covariance` are then the
  // combination's to first order (J Sigma J^T, J the exact derivative of the combination).
  std::shared_ptr<const FixedBodies> fixed_bodies{};
};

}  // namespace bikestab
