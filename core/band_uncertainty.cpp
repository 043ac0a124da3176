#include "core/band_uncertainty.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include "core/canonical.h"
#include "core/files/bp_bicycle.h"
#include "core/input.h"
#include "core/rider/combination_uncertainty.h"

namespace bikestab {

ParamCovariance ParamUncertainty::matrix() const {
  if (covariance) return *covariance;
  ParamCovariance m = ParamCovariance::Zero();
  for (std::size_t i = 0; i < Params::kCount; ++i) m(long(i), long(i)) = std[i] * std[i];
  return m;
}

namespace {

std::optional<SpeedSpread> first_order(const std::optional<double>& v, const std::optional<Gradient>& g,
                                       const ParamCovariance& sigma) {
  if (!v || !g) return std::nullopt;
  Eigen::Matrix<double, 26, 1> gv;
  for (std::size_t i = 0; i < Params::kCount; ++i) gv[long(i)] = (*g)[i];
  SpeedSpread s;
  s.value = *v;
  s.std = std::sqrt(std::max(0.0, gv.dot(sigma * gv)));
  return s;
}

// Linear interpolation between the order statistics (numpy's default).
double percentile(const std::vector<double>& sorted, double q) {
  const double pos = q * double(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - double(lo)) * (sorted[hi] - sorted[lo]);
}

std::optional<SpeedSpread> spread(std::vector<double> x) {
  if (x.empty()) return std::nullopt;
  SpeedSpread s;
  s.samples = static_cast<int>(x.size());
  double sum = 0;
  for (double v : x) sum += v;
  s.value = sum / double(x.size());
  double ss = 0;
  for (double v : x) ss += (v - s.value) * (v - s.value);
  s.std = x.size() > 1 ? std::sqrt(ss / double(x.size() - 1)) : 0.0;
  std::sort(x.begin(), x.end());
  s.p2_5 = percentile(x, 0.025);
  s.p50 = percentile(x, 0.5);
  s.p97_5 = percentile(x, 0.975);
  return s;
}

}  // namespace

BandUncertainty band_uncertainty(const Params& p, const Band& band, const Sensitivities& sens,
                                 const ParamUncertainty& u, const UncertaintyOptions& o) {
  BandUncertainty out;
  out.options = o;
  const ParamCovariance sigma = u.matrix();
  if (o.method == UncertaintyMethod::first_order) {
    out.weave_speed = first_order(band.weave_speed, sens.weave_speed, sigma);
    out.capsize_speed = first_order(band.capsize_speed, sens.capsize_speed, sigma);
    return out;
  }
  // A bicycle with fixed bodies (a rider, loads): draw the bicycle's own parameters and combine
  // the same bodies into every sample (core/rider/combination_uncertainty.h).
  const FixedBodies* fixed = u.fixed_bodies.get();
  const Eigen::SelfAdjointEigenSolver<ParamCovariance> eig(fixed ? fixed->covariance : sigma);
  const ParamCovariance A = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  // The samples are drawn in order from one seeded generator, then their bands evaluated on a
  // few threads: the result does not depend on the number of threads.
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> normal;
  const std::size_t n = static_cast<std::size_t>(o.samples);
  std::vector<Params> samples(n, fixed ? fixed->bicycle : p);
  const Params nominal = fixed ? rider::with_fixed_bodies(fixed->bicycle, *fixed) : p;
  Eigen::Matrix<double, 26, 1> z;
  for (std::size_t k = 0; k < n; ++k) {
    for (long i = 0; i < 26; ++i) z[i] = normal(rng);
    const Eigen::Matrix<double, 26, 1> dp = A * z;
    for (std::size_t i = 0; i < Params::kCount; ++i) samples[k][i] += dp[long(i)];
    if (fixed) {  // the combination's deviation from its nominal, about p (which may carry overrides)
      const Params combined = rider::with_fixed_bodies(samples[k], *fixed);
      for (std::size_t i = 0; i < Params::kCount; ++i) samples[k][i] = p[i] + (combined[i] - nominal[i]);
    }
  }
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> w(n, kNone), c(n, kNone);
  std::vector<char> skip(n, 0);
  auto evaluate = [&](std::size_t from, std::size_t to) {
    for (std::size_t k = from; k < to; ++k) {
      Params& q = samples[k];
      // The pitch inertias do not enter the linearised equations: a sample of one outside what
      // a rigid body allows (the measured ones may sit on that edge) is moved onto it.
      files::realise_pitch_inertias(q);
      if (!check(q).empty()) {
        skip[k] = 1;
        continue;
      }
      const Band b = stability_band(canonical_matrices(q));
      if (b.weave_speed) w[k] = *b.weave_speed;
      if (b.capsize_speed) c[k] = *b.capsize_speed;
    }
  };
  const std::size_t threads =
      std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, std::min<std::size_t>(8, n / 1000 + 1));
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(evaluate, n * t / threads, n * (t + 1) / threads);
  evaluate(0, n / threads);
  for (auto& th : pool) th.join();
  std::vector<double> weave, capsize;
  for (std::size_t k = 0; k < n; ++k) {
    out.skipped += skip[k];
    if (!std::isnan(w[k])) weave.push_back(w[k]);
    if (!std::isnan(c[k])) capsize.push_back(c[k]);
  }
  out.weave_speed = spread(std::move(weave));
  out.capsize_speed = spread(std::move(capsize));
  return out;
}

namespace {

void write_spread(JsonWriter& w, std::string_view key, const std::optional<SpeedSpread>& s, bool mc) {
  w.key(key);
  if (!s) {
    w.null();
    return;
  }
  w.begin_object();
  if (mc) {
    w.key("mean").number(s->value);
    w.key("p2_5").number(*s->p2_5);
    w.key("p50").number(*s->p50);
    w.key("p97_5").number(*s->p97_5);
    w.key("samples").integer(s->samples);
  }
  w.key("std").number(s->std);
  if (!mc) w.key("value").number(s->value);
  w.end_object();
}

}  // namespace

void write_json(JsonWriter& w, const BandUncertainty& u) {
  const bool mc = u.options.method == UncertaintyMethod::monte_carlo;
  w.begin_object();
  write_spread(w, "capsize_speed", u.capsize_speed, mc);
  w.key("method").string(mc ? "monte-carlo" : "first-order");
  if (mc) {
    w.key("samples").integer(u.options.samples);
    w.key("seed").integer(static_cast<long long>(u.options.seed));
    w.key("skipped").integer(u.skipped);
  }
  write_spread(w, "weave_speed", u.weave_speed, mc);
  w.end_object();
}

std::optional<UncertaintyOptions> read_uncertainty_options(const nlohmann::json& j, const std::string& path,
                                                           FieldErrors& errors) {
  const std::size_t before = errors.size();
  if (!read_object(j, path, {}, {"method", "samples", "seed"}, errors, "uncertainty")) return std::nullopt;
  UncertaintyOptions o;
  if (j.contains("method")) {
    const auto& m = j["method"];
    if (m == "first-order")
      o.method = UncertaintyMethod::first_order;
    else if (m == "monte-carlo")
      o.method = UncertaintyMethod::monte_carlo;
    else
      errors.add(field_path(path, "method"), json_text(m), "must be \"first-order\" or \"monte-carlo\"");
  }
  if (j.contains("samples")) {
    if (auto n = read_integer(j["samples"], field_path(path, "samples"), 100, kMaxUncertaintySamples, errors))
      o.samples = static_cast<int>(*n);
  }
  if (j.contains("seed")) {
    if (auto s = read_integer(j["seed"], field_path(path, "seed"), 0, std::int64_t(1) << 53, errors))
      o.seed = static_cast<std::uint64_t>(*s);
  }
  if (errors.size() != before) return std::nullopt;
  return o;
}

std::optional<Params> read_std_dev(const nlohmann::json& j, const std::string& path, FieldErrors& errors) {
  if (!j.is_object()) {
    errors.add(path, json_text(j), "must be an object of standard deviations by parameter name");
    return std::nullopt;
  }
  const std::size_t before = errors.size();
  Params s;
  for (const auto& [k, v] : j.items()) {
    const std::string f = field_path(path, k);
    const auto i = param_index(k);
    if (!i) {
      errors.add(f, json_text(v), "unknown parameter name");
      continue;
    }
    const auto x = read_number(v, f, errors);
    if (x && !(*x >= 0)) errors.add(f, json_text(v), "a standard deviation is not negative");
    if (x) s[*i] = *x;
  }
  if (errors.size() != before) return std::nullopt;
  return s;
}

}  // namespace bikestab
