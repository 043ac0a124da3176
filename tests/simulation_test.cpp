// Nonlinear simulation (core/simulation): accelerations at a state against Basu-Mandal et al.
// 2007, energy conservation, agreement with the linear model, the eigenvalue fit.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <numbers>
#include <random>

#include "core/multibody/convert.h"
#include "core/multibody/equilibrium.h"
#include "core/multibody/linearise.h"
#include "core/modes.h"
#include "core/simulation/fit.h"
#include "core/simulation/simulate.h"
#include "test_support.h"

namespace bikestab {
namespace {

namespace sim = simulation;

multibody::Whipple benchmark_model() { return multibody::model_from_benchmark(test::preset("benchmark")); }

// Basu-Mandal, Chatterjee & Papadopoulos (2007), Proc. R. Soc. A 463:1983-2003, Table 1: the
// benchmark bicycle at a general state (lean ~35.6 deg, steer ~13 deg, rolling at ~2.7 m/s)
// and its accelerations, 13 digits. Transcribed from DynamicistToolKit (dtk/bicycle.py,
// basu_table_one_input / basu_table_one_output). Their angles: psi = pi/2 - lean (lean to the
// right), phi = pi - pitch_moore + lam, psi_f = steer about the upward axis (= our multibody
// steer = -benchmark delta), theta = our multibody yaw (about z up), beta_r the rear wheel
// angle relative to the rear frame (forward rolling positive), z the rear wheel centre height.
TEST(BasuMandal2007, TableOneAccelerations) {
  const multibody::Whipple m = benchmark_model();
  const double lam = std::numbers::pi / 10;
  // Table 1 inputs (their names).
  const double psi = 0.9501292851472, phi = 3.1257073014894, psif = 0.2311385135743;
  const double psid = 0.6068425835418, phid = -0.0119185528069, psifd = 0.4859824687093;
  const double thetad = 0.7830033527065, betard = 8.9129896614890, betafd = 8.0133620584155;
  const double z = 0.2440472102925;
  // Table 1 outputs.
  const double thetadd = 0.8353281706379, psidd = -7.8555281128244, phidd = 0.1205543897884;
  const double psifdd = -4.6198904039403, betardd = 1.8472554144217;

  // Our multibody coordinates: lean, steer, lean rate, steer rate, rear spin relative to the
  // yaw-lean frame (= their rear wheel rate plus their pitch rate: beta_r' + phi').
  const double lean = std::numbers::pi / 2 - psi;
  const double steer = psif;
  const double pitch_moore = std::numbers::pi - phi + lam;
  const double spin = betard + phid;
  const sim::MultibodyAccelerations a = sim::multibody_accelerations(m, lean, steer, -psid, psifd, spin);

  // Their configuration: our pitch (about y left, 0 when upright for the benchmark) is
  // -(pitch_moore - lam); the rear wheel centre height rR cos(lean).
  EXPECT_NEAR(a.pitch, -(pitch_moore - lam), 1e-12);
  EXPECT_NEAR(m.rear_wheel.r * std::cos(lean), z, 1e-12);
  // The dependent rates they print.
  EXPECT_NEAR(a.yaw_rate, thetad, 1e-12);
  EXPECT_NEAR(a.pitch_rate, phid, 1e-12);
  // Their front wheel rate is relative to the fork; ours to the front frame too (kinematics.h).
  EXPECT_NEAR(a.front_spin_rate, betafd, 1e-12);
  // The accelerations, to the 13 digits printed (1e-12 absolute on O(1..10) numbers).
  EXPECT_NEAR(a.lean_acc, -psidd, 1e-12);
  EXPECT_NEAR(a.steer_acc, psifdd, 1e-12);
  EXPECT_NEAR(a.spin_acc, betardd + phidd, 1e-12);
  std::printf("BMC differences: lean'' %.3g steer'' %.3g spin' %.3g pitch %.3g yaw' %.3g\n", a.lean_acc + psidd,
              a.steer_acc - psifdd, a.spin_acc - betardd - phidd, a.pitch + (pitch_moore - lam), a.yaw_rate - thetad);
  (void)thetadd;
}

Canonical benchmark_matrices() { return canonical_matrices(test::preset("benchmark")); }

// The linear solution x(t) = Re(V exp(L t) V^-1 x0) of M q'' + v C1 q' + (g K0 + v^2 K2) q = 0,
// by Eigen's eigensolver (independent of the integrator), benchmark convention.
struct LinearExact {
  Eigen::Matrix4cd V, Vinv;
  Eigen::Vector4cd lambda;
  LinearExact(const Canonical& c, double v) {
    const Eigen::Matrix2d Minv = c.M.inverse();
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    A.topRightCorner<2, 2>().setIdentity();
    A.bottomLeftCorner<2, 2>() = -Minv * (c.g * c.K0 + v * v * c.K2);
    A.bottomRightCorner<2, 2>() = -Minv * (v * c.C1);
    const Eigen::EigenSolver<Eigen::Matrix4d> es(A);
    V = es.eigenvectors();
    Vinv = V.inverse();
    lambda = es.eigenvalues();
  }
  Eigen::Vector4d at(double t, const Eigen::Vector4d& x0) const {
    const Eigen::Vector4cd c = Vinv * x0.cast<std::complex<double>>();
    Eigen::Vector4cd e;
    for (int k = 0; k < 4; ++k) e(k) = std::exp(lambda(k) * t) * c(k);
    return (V * e).real();
  }
};

std::complex<double> weave_of(const Canonical& c, double v) {
  const EigenResult r = eigen_at(c, v);
  for (const auto& p : r.modes)
    if (p.mode == Mode::weave && p.s.imag() > 0) return p.s;
  ADD_FAILURE() << "no weave at " << v;
  return {};
}

sim::Request small_push(double v, sim::Setting s = sim::Setting::free_rolling) {
  sim::Request r;
  r.setting = s;
  r.initial.speed = v;
  r.initial.roll_rate = 1e-4;
  r.duration = 5;
  r.interval = 0.01;
  return r;
}

// Meijaard et al. 2007's example: 4.6 m/s, roll rate 0.5 rad/s; the weave decays, the energy
// stays (free rolling has no driving torque), the speed rises (the bicycle's mass centre drops
// back to upright) and settles.
TEST(Simulation, FreeRollingConservesEnergy) {
  const multibody::Whipple m = benchmark_model();
  sim::Request r;
  r.initial.speed = 4.6;
  r.initial.roll_rate = 0.5;
  r.duration = 10;
  r.interval = 0.01;
  const sim::Result out = sim::simulate(m, r);
  ASSERT_FALSE(out.fell);
  ASSERT_EQ(out.samples.size(), 1001U);
  const double E0 = out.samples.front().energy;
  double drift = 0;
  for (const auto& s : out.samples) drift = std::max(drift, std::abs(s.energy - E0) / std::abs(E0));
  std::printf("energy drift %.3g over 10 s, %ld evaluations, %ld steps\n", drift, out.rhs_evaluations, out.steps);
  EXPECT_LE(drift, 1e-9);
  // The weave decays: the roll rate at the end is small.
  EXPECT_LT(std::abs(out.samples.back().roll_rate), 0.02);
  // The speed rose and settled: the last two seconds vary by little.
  const double v_end = out.samples.back().speed;
  EXPECT_GT(v_end, 4.6);
  for (std::size_t i = 800; i < out.samples.size(); ++i) EXPECT_NEAR(out.samples[i].speed, v_end, 1e-3);
  // The state is the multibody reduction's: the front contact stays on the ground (its
  // pitch solves the constraint) and the contact paths are continuous.
  EXPECT_NEAR(out.samples.back().x, 0, 60);
}

// Small disturbances: the nonlinear roll and steer follow the linear solution.
void expect_linear(double v, sim::Setting setting) {
  const multibody::Whipple m = benchmark_model();
  const Canonical c = benchmark_matrices();
  const sim::Request r = small_push(v, setting);
  const sim::Result out = sim::simulate(m, r, &c);
  ASSERT_FALSE(out.fell);
  ASSERT_EQ(out.linear.size(), out.samples.size());
  const LinearExact lin(c, v);
  const Eigen::Vector4d x0(0, 0, 1e-4, 0);
  double err_roll = 0, err_steer = 0, max_roll = 0, max_steer = 0, err_core = 0;
  for (std::size_t i = 0; i < out.samples.size(); ++i) {
    const auto& s = out.samples[i];
    const Eigen::Vector4d x = lin.at(s.t, x0);
    err_roll = std::max(err_roll, std::abs(s.roll - x(0)));
    err_steer = std::max(err_steer, std::abs(s.steer - x(1)));
    max_roll = std::max(max_roll, std::abs(x(0)));
    max_steer = std::max(max_steer, std::abs(x(1)));
    err_core = std::max({err_core, std::abs(out.linear[i].roll - x(0)), std::abs(out.linear[i].steer - x(1))});
  }
  std::printf("v %.1f: roll %.3g steer %.3g relative; core linear %.3g\n", v, err_roll / max_roll,
              err_steer / max_steer, err_core / max_roll);
  EXPECT_LE(err_roll / max_roll, 1e-3);
  EXPECT_LE(err_steer / max_steer, 1e-3);
  // The result's own linear response (the same integrator on the linear equations): the
  // absolute tolerance 1e-10 per step on an amplitude of ~1e-5 allows ~1e-5 relative.
  EXPECT_LE(err_core / max_roll, 1e-5);
}

TEST(Simulation, FollowsLinearInsideTheBand) { expect_linear(5.0, sim::Setting::free_rolling); }
TEST(Simulation, FollowsLinearBelowTheBand) { expect_linear(4.0, sim::Setting::free_rolling); }
TEST(Simulation, ConstantSpeedFollowsLinear) {
  expect_linear(5.0, sim::Setting::constant_speed);
  expect_linear(4.0, sim::Setting::constant_speed);
}

// Tiny disturbances: free rolling and constant speed agree (the speed changes at second order).
TEST(Simulation, SettingsAgreeForTinyDisturbances) {
  const multibody::Whipple m = benchmark_model();
  const sim::Result a = sim::simulate(m, small_push(4.0, sim::Setting::free_rolling));
  const sim::Result b = sim::simulate(m, small_push(4.0, sim::Setting::constant_speed));
  ASSERT_EQ(a.samples.size(), b.samples.size());
  double err = 0, amp = 0;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    err = std::max({err, std::abs(a.samples[i].roll - b.samples[i].roll), std::abs(a.samples[i].steer - b.samples[i].steer)});
    amp = std::max(amp, std::abs(a.samples[i].roll));
    EXPECT_NEAR(a.samples[i].speed, 4.0, 1e-6);
  }
  EXPECT_LE(err / amp, 1e-6);
}

// Below the band the weave grows at the rate Re(weave): the fitted eigenvalue of the simulated
// roll rate and steer angle.
std::vector<std::vector<double>> channels_of(const sim::Result& out) {
  std::vector<std::vector<double>> ch(2);
  for (const auto& s : out.samples) {
    ch[0].push_back(s.roll_rate);
    ch[1].push_back(s.steer);
  }
  return ch;
}
std::vector<double> times_of(const sim::Result& out) {
  std::vector<double> t;
  for (const auto& s : out.samples) t.push_back(s.t);
  return t;
}

TEST(Simulation, WeaveGrowthRateIsTheEigenvalue) {
  const multibody::Whipple m = benchmark_model();
  const double v = 4.0;
  const std::complex<double> weave = weave_of(benchmark_matrices(), v);
  ASSERT_GT(weave.real(), 0);
  const sim::Result out = sim::simulate(m, small_push(v));
  const sim::FitResult f = sim::fit_eigenvalues({times_of(out), channels_of(out), 4});
  ASSERT_GE(f.weave, 0);
  const std::complex<double> s = f.eigenvalues[static_cast<std::size_t>(f.weave)].s;
  std::printf("growth %.10g vs Re(weave) %.10g\n", s.real(), weave.real());
  EXPECT_NEAR(s.real(), weave.real(), 1e-3 * std::abs(weave.real()));
}

// The fit recovers the weave of a simulated small-disturbance run, and with noise at 20 dB
// signal-to-noise within 2 %, inside its 95 % interval.
TEST(Fit, RecoversTheWeave) {
  const multibody::Whipple m = benchmark_model();
  for (double v : {4.0, 5.0}) {
    const std::complex<double> weave = weave_of(benchmark_matrices(), v);
    const sim::Result out = sim::simulate(m, small_push(v));
    const sim::FitResult f = sim::fit_eigenvalues({times_of(out), channels_of(out), 4});
    ASSERT_GE(f.weave, 0);
    const std::complex<double> s = f.eigenvalues[static_cast<std::size_t>(f.weave)].s;
    std::printf("v %.1f: fit %.10g%+.10gi, model %.10g%+.10gi\n", v, s.real(), s.imag(), weave.real(), weave.imag());
    EXPECT_LE(std::abs(s - weave), 1e-3 * std::abs(weave));
  }
}

TEST(Fit, NoisyWeaveInsideItsInterval) {
  const multibody::Whipple m = benchmark_model();
  const double v = 5.0;
  const std::complex<double> weave = weave_of(benchmark_matrices(), v);
  const sim::Result out = sim::simulate(m, small_push(v));
  std::vector<std::vector<double>> ch = channels_of(out);
  std::mt19937_64 rng(20261216);
  for (auto& c : ch) {
    double ms = 0;
    for (double x : c) ms += x * x;
    const double rms = std::sqrt(ms / static_cast<double>(c.size()));
    std::normal_distribution<double> noise(0.0, rms / 10.0);  // 20 dB: power ratio 100
    for (double& x : c) x += noise(rng);
  }
  const sim::FitResult f = sim::fit_eigenvalues({times_of(out), ch, 4});
  ASSERT_GE(f.weave, 0);
  const auto& e = f.eigenvalues[static_cast<std::size_t>(f.weave)];
  std::printf("noisy fit %.6g%+.6gi +- %.3g, %.3g; model %.6g%+.6gi\n", e.s.real(), e.s.imag(), e.re_halfwidth,
              e.im_halfwidth, weave.real(), weave.imag());
  EXPECT_LE(std::abs(e.s - weave), 0.02 * std::abs(weave));
  EXPECT_LE(std::abs(e.s.real() - weave.real()), e.re_halfwidth);
  EXPECT_LE(std::abs(e.s.imag() - weave.imag()), e.im_halfwidth);
  // The interval is informative, not a blanket: narrower than 10 % of |weave|.
  EXPECT_LT(e.re_halfwidth, 0.1 * std::abs(weave));
}

// A fall: pushed hard at low speed, the bicycle reaches the roll limit and says when.
TEST(Simulation, FallIsDetected) {
  const multibody::Whipple m = benchmark_model();
  sim::Request r;
  r.initial.speed = 1.0;
  r.initial.roll = 0.05;
  r.duration = 5;
  r.roll_limit = 1.0;
  const sim::Result out = sim::simulate(m, r);
  ASSERT_TRUE(out.fell);
  ASSERT_TRUE(out.fall_time.has_value());
  EXPECT_EQ(out.fall_reason, "roll limit");
  EXPECT_LT(*out.fall_time, 5.0);
  EXPECT_NEAR(std::abs(out.samples.back().roll), 1.0, 1e-9);
  EXPECT_NEAR(out.samples.back().t, *out.fall_time, 1e-12);
}

// A state where the front wheel cannot reach the ground is refused.
TEST(Simulation, NoContactIsRefused) {
  const multibody::Whipple m = benchmark_model();
  sim::Request r;
  r.initial.speed = 3;
  r.initial.roll = 1.5;
  r.initial.steer = 1.0;
  EXPECT_THROW((void)sim::simulate(m, r), std::domain_error);
  EXPECT_THROW((void)sim::accelerations(m, r.initial, sim::Setting::free_rolling), std::domain_error);
}

// The steer torque enters as the linear model's: a small torque pulse, compared with the
// linear response of the result (its own linear integration).
void expect_push_linear(const sim::Push& push) {
  const multibody::Whipple m = benchmark_model();
  const Canonical c = benchmark_matrices();
  sim::Request r = small_push(5.0);
  r.initial.roll_rate = 0;
  r.push = push;
  const sim::Result out = sim::simulate(m, r, &c);
  ASSERT_EQ(out.linear.size(), out.samples.size());
  double err = 0, amp = 0;
  for (std::size_t i = 0; i < out.samples.size(); ++i) {
    err = std::max({err, std::abs(out.samples[i].roll - out.linear[i].roll),
                    std::abs(out.samples[i].steer - out.linear[i].steer)});
    amp = std::max(amp, std::abs(out.linear[i].roll));
  }
  std::printf("push: amplitude %.3g, relative difference %.3g\n", amp, err / amp);
  EXPECT_GT(amp, 1e-6);
  EXPECT_LE(err / amp, 1e-3);
}

TEST(Simulation, SteerTorquePulseFollowsLinear) {
  sim::Push p;
  p.steer_torque = {sim::Profile::Shape::pulse, 1e-3, 0.2, 0.1};
  expect_push_linear(p);
}

TEST(Simulation, LateralForcePulseFollowsLinear) {
  sim::Push p;
  p.lateral_force = {sim::Profile::Shape::pulse, 0.1, 0.5, 0.1};
  expect_push_linear(p);
  p.point_x = 0.5;
  p.point_z = -1.2;
  expect_push_linear(p);
}

// The linear generalised forces of a lateral force F at (xP, zP) of the rear frame, from the
// benchmark's kinematics: T_phi = -zP F (the height), T_delta = xP c cos(lam) / w F (the yaw
// rate psi' = (v delta + c delta') cos(lam) / w moves the point sideways at xP psi').
TEST(Simulation, LateralForceGeneralisedForces) {
  const Params& p = test::preset("benchmark");
  sim::Push push;
  push.point_x = 0.5;
  push.point_z = -1.2;
  const auto q = sim::lateral_force_coefficients(benchmark_model(), push);
  EXPECT_NEAR(q[0], 1.2, 1e-12);
  EXPECT_NEAR(q[1], 0.5 * p.c * std::cos(p.lam) / p.w, 1e-12);
  const auto qc = sim::lateral_force_coefficients(benchmark_model(), sim::Push{});  // the rear frame mass centre
  EXPECT_NEAR(qc[0], -p.zB, 1e-12);
  EXPECT_NEAR(qc[1], p.xB * p.c * std::cos(p.lam) / p.w, 1e-12);
}

}  // namespace
}  // namespace bikestab
