#include "core/simulation/fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bikestab::simulation {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// theta = [sigma_1, omega_1, ..., sigma_p, omega_p, sigma_{p+1}, ..., sigma_{p+r}].
struct Shape {
  int pairs = 0, reals = 0;
  int params() const { return 2 * pairs + reals; }
  int columns() const { return 2 * pairs + reals; }
};

MatrixXd basis(const Shape& sh, const VectorXd& theta, const VectorXd& tau) {
  MatrixXd Phi(tau.size(), sh.columns());
  for (Eigen::Index i = 0; i < tau.size(); ++i) {
    const double t = tau(i);
    for (int k = 0; k < sh.pairs; ++k) {
      const double e = std::exp(theta(2 * k) * t), w = theta(2 * k + 1) * t;
      Phi(i, 2 * k) = e * std::cos(w);
      Phi(i, 2 * k + 1) = e * std::sin(w);
    }
    for (int k = 0; k < sh.reals; ++k) Phi(i, 2 * sh.pairs + k) = std::exp(theta(2 * sh.pairs + k) * t);
  }
  return Phi;
}

// The residual of the best amplitudes, stacked channel after channel.
VectorXd residual(const Shape& sh, const VectorXd& theta, const VectorXd& tau, const MatrixXd& Y) {
  const MatrixXd Phi = basis(sh, theta, tau);
  const Eigen::ColPivHouseholderQR<MatrixXd> qr(Phi);
  const MatrixXd R = Y - Phi * qr.solve(Y);
  return Eigen::Map<const VectorXd>(R.data(), R.size());
}

MatrixXd jacobian(const Shape& sh, const VectorXd& theta, const VectorXd& tau, const MatrixXd& Y) {
  MatrixXd J(Y.size(), sh.params());
  for (int j = 0; j < sh.params(); ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(theta(j)));
    VectorXd tp = theta, tm = theta;
    tp(j) += h;
    tm(j) -= h;
    J.col(j) = (residual(sh, tp, tau, Y) - residual(sh, tm, tau, Y)) / (2 * h);
  }
  return J;
}

// Matrix pencil: the `order` eigenvalues of the stacked Hankel matrices.
std::vector<std::complex<double>> pencil(const MatrixXd& Y, double dt, int order) {
  const auto N = static_cast<int>(Y.rows());
  const auto C = static_cast<int>(Y.cols());
  const int L = std::clamp(N / 3, order, 250);
  const int rows = N - L;
  MatrixXd H(static_cast<Eigen::Index>(rows) * C, L + 1);
  for (int c = 0; c < C; ++c)
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j <= L; ++j) H(static_cast<Eigen::Index>(c) * rows + i, j) = Y(i + j, c);
  const Eigen::BDCSVD<MatrixXd> svd(H, Eigen::ComputeThinV);
  const MatrixXd V = svd.matrixV().leftCols(order);
  const MatrixXd V1 = V.topRows(L), V2 = V.bottomRows(L);
  const MatrixXd A = V1.completeOrthogonalDecomposition().solve(V2);
  const Eigen::EigenSolver<MatrixXd> es(A);
  std::vector<std::complex<double>> s;
  s.reserve(static_cast<std::size_t>(order));
  for (int k = 0; k < order; ++k) s.push_back(std::log(es.eigenvalues()(k)) / dt);
  return s;
}

}  // namespace

FitResult fit_eigenvalues(const FitInput& in) {
  const auto N = static_cast<Eigen::Index>(in.t.size());
  if (in.order < 1 || in.order > 8) throw std::invalid_argument("order must be between 1 and 8");
  if (in.channels.empty()) throw std::invalid_argument("no channel");
  if (N < 4 * in.order + 8) throw std::invalid_argument("too few samples for the order");
  const double dt = (in.t.back() - in.t.front()) / static_cast<double>(N - 1);
  if (!(dt > 0)) throw std::invalid_argument("times must ascend");
  for (Eigen::Index i = 1; i < N; ++i) {
    const double step = in.t[static_cast<std::size_t>(i)] - in.t[static_cast<std::size_t>(i - 1)];
    if (!(std::abs(step - dt) <= 1e-6 * dt)) throw std::invalid_argument("times must be equally spaced");
  }
  const auto C = static_cast<Eigen::Index>(in.channels.size());
  MatrixXd Y(N, C);
  for (Eigen::Index c = 0; c < C; ++c) {
    const auto& ch = in.channels[static_cast<std::size_t>(c)];
    if (static_cast<Eigen::Index>(ch.size()) != N) throw std::invalid_argument("a channel's length differs from the times'");
    for (Eigen::Index i = 0; i < N; ++i) Y(i, c) = ch[static_cast<std::size_t>(i)];
    const double rms = Y.col(c).norm() / std::sqrt(static_cast<double>(N));
    if (!(rms > 0) || !std::isfinite(rms)) throw std::invalid_argument("a channel is zero or not finite");
    Y.col(c) /= rms;
  }
  VectorXd tau(N);
  for (Eigen::Index i = 0; i < N; ++i) tau(i) = in.t[static_cast<std::size_t>(i)] - in.t.front();

  // 1. start
  const std::vector<std::complex<double>> s0 = pencil(Y, dt, in.order);
  std::vector<std::complex<double>> pairs;
  std::vector<double> reals;
  for (const auto& s : s0) {
    if (std::abs(s.imag()) > 1e-9 * std::max(1.0, std::abs(s))) {
      if (s.imag() > 0) pairs.push_back(s);
    } else {
      reals.push_back(s.real());
    }
  }
  Shape sh{static_cast<int>(pairs.size()), static_cast<int>(reals.size())};
  VectorXd theta(sh.params());
  for (int k = 0; k < sh.pairs; ++k) {
    theta(2 * k) = pairs[static_cast<std::size_t>(k)].real();
    theta(2 * k + 1) = pairs[static_cast<std::size_t>(k)].imag();
  }
  for (int k = 0; k < sh.reals; ++k) theta(2 * sh.pairs + k) = reals[static_cast<std::size_t>(k)];

  // 2. refine (Levenberg-Marquardt on the projected residual)
  FitResult out;
  out.samples = static_cast<int>(N);
  VectorXd r = residual(sh, theta, tau, Y);
  double cost = r.squaredNorm();
  double mu = 1e-3;
  MatrixXd J = jacobian(sh, theta, tau, Y);
  for (int it = 0; it < 200; ++it) {
    out.iterations = it + 1;
    const MatrixXd JtJ = J.transpose() * J;
    const VectorXd g = J.transpose() * r;
    MatrixXd A = JtJ;
    A.diagonal() += mu * JtJ.diagonal().cwiseMax(1e-12);
    const VectorXd step = -A.ldlt().solve(g);
    const VectorXd trial = theta + step;
    const VectorXd rt = residual(sh, trial, tau, Y);
    const double ct = rt.squaredNorm();
    if (std::isfinite(ct) && ct < cost) {
      const double gain = (cost - ct) / std::max(cost, 1e-300);
      theta = trial;
      r = rt;
      cost = ct;
      mu = std::max(mu / 3, 1e-12);
      J = jacobian(sh, theta, tau, Y);
      if (gain < 1e-15 || step.norm() <= 1e-13 * (1 + theta.norm())) break;
    } else {
      mu *= 4;
      if (mu > 1e12) break;
    }
  }

  // 3. confidence
  const double dof = static_cast<double>(Y.size() - sh.params() - static_cast<Eigen::Index>(sh.columns()) * C);
  const double s2 = cost / std::max(dof, 1.0);
  const MatrixXd cov = s2 * (J.transpose() * J).ldlt().solve(MatrixXd::Identity(sh.params(), sh.params()));
  constexpr double z95 = 1.959963984540054;
  double best_w = -1;
  for (int k = 0; k < sh.pairs; ++k) {
    FittedEigenvalue e;
    e.s = {theta(2 * k), std::abs(theta(2 * k + 1))};
    e.re_halfwidth = z95 * std::sqrt(std::max(0.0, cov(2 * k, 2 * k)));
    e.im_halfwidth = z95 * std::sqrt(std::max(0.0, cov(2 * k + 1, 2 * k + 1)));
    e.oscillatory = true;
    out.eigenvalues.push_back(e);
  }
  std::sort(out.eigenvalues.begin(), out.eigenvalues.end(),
            [](const FittedEigenvalue& a, const FittedEigenvalue& b) { return a.s.imag() > b.s.imag(); });
  for (int k = 0; k < sh.reals; ++k) {
    const int j = 2 * sh.pairs + k;
    FittedEigenvalue e;
    e.s = {theta(j), 0.0};
    e.re_halfwidth = z95 * std::sqrt(std::max(0.0, cov(j, j)));
    out.eigenvalues.push_back(e);
  }
  for (std::size_t k = 0; k < out.eigenvalues.size(); ++k)
    if (out.eigenvalues[k].oscillatory && out.eigenvalues[k].s.imag() > best_w) {
      best_w = out.eigenvalues[k].s.imag();
      out.weave = static_cast<int>(k);
    }
  out.rms_residual = std::sqrt(cost / static_cast<double>(Y.size()));
  return out;
}

}  // namespace bikestab::simulation
