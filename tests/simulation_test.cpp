// Nonlinear simulation (core/simulation): accelerations at a state against Basu-Mandal et al.
// 2007, energy conservation, agreement with the linear model, the eigenvalue fit.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/multibody/convert.h"
#include "core/multibody/equilibrium.h"
#include "core/multibody/linearise.h"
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

}  // namespace
}  // namespace bikestab
