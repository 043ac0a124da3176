// Eigenvalues fitted to a time series (docs/SIMULATION.md, "Eigenvalues from a time series"),
// as Kooijman, Schwab & Meijaard (2008) validate the model against an instrumented bicycle
// coasting freely: the channels (roll rate, steer angle or rate, ...) of a free motion are sums
// of damped exponentials sharing the eigenvalues of the linear system,
//   y_c(t) = sum_k a_ck e^{s_k t}   (complex s_k in conjugate pairs, real amplitudes),
// and the eigenvalues are the parameters of a nonlinear least-squares fit.
//  1. start: the matrix-pencil method (Hua & Sarkar 1990) on the channels' Hankel matrices
//     stacked, truncated to `order` singular values;
//  2. refine: variable projection (Golub & Pereyra 1973): Gauss-Newton with Levenberg damping
//     on the eigenvalues, the amplitudes eliminated by linear least squares; each channel
//     weighted by 1 / its RMS (units differ);
//  3. confidence: the covariance s^2 (J^T J)^-1 of the projected residual's Jacobian J,
//     s^2 = residual sum of squares / degrees of freedom; intervals at 95 % (1.96 sigma).
// The samples must be equally spaced.
#pragma once

#include <complex>
#include <string>
#include <vector>

namespace bikestab::simulation {

struct FitInput {
  std::vector<double> t;                       // s, equally spaced, ascending
  std::vector<std::vector<double>> channels;   // each the length of t
  int order = 4;                               // eigenvalues (a complex pair counts two)
};

struct FittedEigenvalue {
  std::complex<double> s;       // 1/s (the member of a pair with positive imaginary part)
  double re_halfwidth = 0;      // 95 % confidence half-widths
  double im_halfwidth = 0;
  bool oscillatory = false;
};

struct FitResult {
  std::vector<FittedEigenvalue> eigenvalues;  // pairs first (imaginary part descending), then reals
  int weave = -1;                             // index of the oscillatory one with the largest frequency
  double rms_residual = 0;                    // weighted, relative to the weighted signal RMS
  int iterations = 0;
  int samples = 0;
};

// Throws std::invalid_argument (with the reason) on unusable input: fewer than 4 * order
// samples, unequal spacing, a channel of the wrong length or all zero.
FitResult fit_eigenvalues(const FitInput& in);

}  // namespace bikestab::simulation
