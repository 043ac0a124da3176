#include "core/rider/placement.h"

#include <cmath>
#include <numbers>

#include "core/loads/loads.h"

namespace bikestab::rider {

SeatGeometry read_seat_geometry(const files::TextFile& measured, FieldErrors& errors) {
  SeatGeometry g;
  const std::pair<const char*, double*> fields[] = {{"lcs", &g.lcs},   {"hbb", &g.hbb}, {"lsp", &g.lsp},
                                                    {"lst", &g.lst},   {"lamst", &g.lamst}, {"whb", &g.whb},
                                                    {"LhbR", &g.LhbR}, {"LhbF", &g.LhbF}};
  for (const auto& [name, out] : fields) {
    if (auto v = files::require_single(measured, name, errors)) {
      if (!(v->value > 0))
        errors.add(measured.field(name), format_number(v->value), "must be positive (to seat a rider)");
      else
        *out = v->value;
    }
  }
  return g;
}

namespace {

constexpr double kDeg = std::numbers::pi / 180;
constexpr std::string_view kSolved[] = {"PJ1extension", "J1J2flexion",   "CA1extension",
                                        "CA1adduction", "CA1rotation",   "A1A2extension"};

Configuration with_joints(Configuration c, const Eigen::Matrix<double, 10, 1>& u) {
  for (std::size_t i = 0; i < 6; ++i) c[kSolved[i]] = u[static_cast<Eigen::Index>(i)];
  // the right side mirrors the left
  c["PK1extension"] = c["PJ1extension"];
  c["K1K2flexion"] = c["J1J2flexion"];
  c["CB1extension"] = c["CA1extension"];
  c["CB1abduction"] = -c["CA1adduction"];
  c["CB1rotation"] = -c["CA1rotation"];
  c["B1B2extension"] = c["A1A2extension"];
  return c;
}

// The Yeadon frame (x left, y backward, z up) to the benchmark frame (x forward, y right, z down).
const Eigen::Matrix3d kYeadonToBenchmark = (Eigen::Matrix3d() << 0, -1, 0, -1, 0, 0, 0, 0, -1).finished();

}  // namespace

PlacedRider place_rider(const Human& human, const Configuration& cfg, const SeatGeometry& g, const Params& bicycle,
                        const std::string& where) {
  const double l = g.lsp + g.lst;
  const double drop = bicycle.rR - g.hbb;
  if (g.lcs * g.lcs <= drop * drop)
    throw ValidationError({{where, format_number(g.lcs),
                            "the chain stay lcs must be longer than the rear hub's height above the bottom bracket "
                            "(rR - hbb) to locate the bottom bracket"}});
  const double xbb = std::sqrt(g.lcs * g.lcs - drop * drop);
  // The seat (the Yeadon origin) in the benchmark frame.
  const Eigen::Vector3d seat(xbb - l * std::cos(g.lamst), 0, -g.hbb - l * std::sin(g.lamst));
  const double half = 0.25 * g.whb * g.whb;

  using Vec = Eigen::Matrix<double, 10, 1>;
  auto residual = [&](const Vec& u) {
    const auto lm = human.landmarks(with_joints(cfg, u));
    Vec r;
    // heel on the bottom bracket (in the bicycle's plane)
    r[0] = lm.left_heel.y() + l * std::cos(g.lamst);
    r[1] = lm.left_heel.z() + l * std::sin(g.lamst);
    // (ay, az), (by, bz): front and rear hub to the grip in the plane (Yeadon y, z)
    r[2] = std::sqrt(u[6] * u[6] + u[7] * u[7] + half) - g.LhbF;
    r[3] = std::sqrt(u[8] * u[8] + u[9] * u[9] + half) - g.LhbR;
    r[4] = u[6] - u[8] - bicycle.w;
    r[5] = u[7] - u[9] + bicycle.rF - bicycle.rR;
    // the hand on the grip, the elbow's hinge horizontal
    r[6] = lm.left_hand.x() - 0.5 * g.whb;
    r[7] = lm.left_hand.y() - (u[8] + seat.x());
    r[8] = lm.left_hand.z() - (u[9] + bicycle.rR + seat.z());
    r[9] = lm.left_elbow_axis.z();
    return r;
  };
  // BicycleParameters' starting point: a seated rider.
  Vec u;
  u << -90 * kDeg, 75 * kDeg, -15 * kDeg, 2 * kDeg, 2 * kDeg, -40 * kDeg, g.LhbF * std::cos(45 * kDeg),
      g.LhbF * std::sin(45 * kDeg), -g.LhbR * std::cos(30 * kDeg), g.LhbR * std::sin(30 * kDeg);
  Vec r = residual(u);
  bool converged = false;
  Eigen::Matrix<double, 10, 10> J;
  bool fresh = false;  // J from differences at the current u (else a Broyden update)
  auto differences = [&] {
    for (Eigen::Index k = 0; k < 10; ++k) {  // forward differences (the root does not depend on J)
      const double h = 1e-8 * std::max(1.0, std::abs(u[k]));
      Vec up = u;
      up[k] += h;
      J.col(k) = (residual(up) - r) / h;
    }
    fresh = true;
  };
  differences();
  for (int it = 0; it < 200 && !converged; ++it) {
    Vec step = J.partialPivLu().solve(r);
    if (!step.allFinite()) {
      if (fresh) break;
      differences();
      continue;
    }
    // Damped: at most 0.2 (rad or m) a component, halved until the residual decreases, so
    // that the solve stays on the branch of postures it starts in (the arm has several).
    const double biggest = step.lpNorm<Eigen::Infinity>();
    if (biggest > 0.2) step *= 0.2 / biggest;
    Vec next = u - step;
    Vec rn = residual(next);
    if (!(rn.norm() < r.norm()) && r.norm() > 1e-13) {
      if (!fresh) {  // a poor secant model: differences again, from the same point
        differences();
        continue;
      }
      for (int halvings = 0; halvings < 30 && !(rn.norm() < r.norm()); ++halvings) {
        step *= 0.5;
        next = u - step;
        rn = residual(next);
      }
    }
    // Broyden's update of J along the step taken (s = next - u = -step)
    const Vec ds = -step, dr = rn - r;
    if (ds.squaredNorm() > 0) J += (dr - J * ds) * ds.transpose() / ds.squaredNorm();
    fresh = false;
    u = next;
    r = rn;
    converged = step.lpNorm<Eigen::Infinity>() < 1e-14 * std::max(1.0, u.lpNorm<Eigen::Infinity>()) ||
                r.lpNorm<Eigen::Infinity>() < 1e-15;
  }
  const std::string handlebar = "the rider cannot reach the handlebars from the seat: no posture puts the heels on the "
                                "bottom bracket and the hands on the grips (LhbR, LhbF, whb) with the arms and legs of "
                                "the measurements";
  if (!r.allFinite() || r.lpNorm<Eigen::Infinity>() > 1e-9) throw ValidationError({{where, "no solution", handlebar}});
  // The joint angles are defined modulo 2 pi: take each into (-pi, pi].
  for (Eigen::Index k = 0; k < 6; ++k) u[k] = std::remainder(u[k], 2 * std::numbers::pi);
  PlacedRider out;
  out.configuration = with_joints(cfg, u);
  for (std::size_t i = 0; i < kConfigurationNames.size(); ++i) {
    const auto [lo, hi] = kConfigurationRanges[i];
    const double a = out.configuration.angles[i];
    if (a < lo || a > hi)
      throw ValidationError({{where, std::string(kConfigurationNames[i]) + " = " + format_number(a),
                              handlebar + " (the posture that does needs " + std::string(kConfigurationNames[i]) +
                                  " outside its range [" + format_number(lo) + ", " + format_number(hi) + "] rad)"}});
  }
  const loads::RigidBody y = human.body(out.configuration);
  out.body.mass = y.mass;
  out.body.com = seat + kYeadonToBenchmark * y.com;
  out.body.inertia = kYeadonToBenchmark.transpose() * y.inertia * kYeadonToBenchmark;
  return out;
}

Params add_rider(const Params& bicycle, const PlacedRider& rider) {
  return loads::with_body(bicycle, loads::Frame::rear,
                          loads::combine(loads::frame_body(bicycle, loads::Frame::rear), rider.body));
}

}  // namespace bikestab::rider
