// Eigenvalues, eigenvectors and mode labels.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <random>

#include "core/modes.h"
#include "core/stability.h"
#include "core/sweep.h"
#include "test_support.h"

namespace bikestab {
namespace {

using test::digits;
using test::kPublished;
using test::kTwoAlgorithms;

std::vector<const Preset*> benchmark_presets() {
  std::vector<const Preset*> out;
  for (const auto& p : presets())
    if (p.bicycle.benchmark()) out.push_back(&p);
  return out;
}

// Table 2 of Meijaard et al. (2007): 40-digit eigenvalues at 0..10 m/s, and the names.
TEST(Eigen, BenchmarkTable2MatchesFortyDigitValues) {
  const auto table = test::reference()["eigenvalues_table2"];
  const Canonical m = canonical_matrices(test::preset("benchmark"));
  for (const auto& row : table) {
    const double v = row["v"].get<double>();
    const EigenResult r = eigen_at(m, v);
    const auto& d = row["digits40"];
    if (d.contains("real_eigenvalues")) {
      std::vector<double> got, want;
      for (const auto& e : r.modes) {
        EXPECT_EQ(e.s.imag(), 0) << "v=" << v;
        got.push_back(e.s.real());
      }
      for (const auto& x : d["real_eigenvalues"]) want.push_back(static_cast<double>(digits(x)));
      std::sort(got.begin(), got.end());
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(got[i], want[i], kPublished) << "v=" << v;
      continue;
    }
    int seen = 0;
    for (const auto& e : r.modes) {
      switch (e.mode) {
        case Mode::castor:
          EXPECT_NEAR(e.s.real(), static_cast<double>(digits(d["caster"])), kPublished) << "v=" << v;
          EXPECT_EQ(e.s.imag(), 0);
          ++seen;
          break;
        case Mode::capsize:
          EXPECT_NEAR(e.s.real(), static_cast<double>(digits(d["capsize"])), kPublished) << "v=" << v;
          EXPECT_EQ(e.s.imag(), 0);
          ++seen;
          break;
        case Mode::weave:
          EXPECT_NEAR(e.s.real(), static_cast<double>(digits(d["weave"][0])), kPublished) << "v=" << v;
          EXPECT_NEAR(std::abs(e.s.imag()), static_cast<double>(digits(d["weave"][1])), kPublished) << "v=" << v;
          ++seen;
          break;
        default: ADD_FAILURE() << "unexpected mode " << mode_name(e.mode) << " at v=" << v;
      }
    }
    EXPECT_EQ(seen, 4) << "v=" << v;
  }
}

// The 4x4 state matrix A = [[0, I], [-M^-1 K, -M^-1 v C1]] and Eigen's general eigensolver: a
// second algorithm for the same eigenvalues.
std::vector<std::complex<double>> reference_eigenvalues(const Canonical& m, double v) {
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  const Eigen::Matrix2d Minv = m.M.inverse();
  A.block<2, 2>(0, 2) = Eigen::Matrix2d::Identity();
  A.block<2, 2>(2, 0) = -Minv * (m.g * m.K0 + v * v * m.K2);
  A.block<2, 2>(2, 2) = -Minv * (v * m.C1);
  Eigen::EigenSolver<Eigen::Matrix4d> es(A);
  std::vector<std::complex<double>> out(es.eigenvalues().data(), es.eigenvalues().data() + 4);
  return out;
}

// Match each of our roots to the nearest reference root, one to one.
double max_relative_mismatch(const EigenResult& r, std::vector<std::complex<double>> ref) {
  double worst = 0;
  for (const auto& e : r.modes) {
    auto it = std::min_element(ref.begin(), ref.end(),
                               [&](auto a, auto b) { return std::abs(a - e.s) < std::abs(b - e.s); });
    worst = std::max(worst, std::abs(*it - e.s) / std::max(1.0, std::abs(e.s)));
    ref.erase(it);
  }
  return worst;
}

TEST(Eigen, QuarticSolverAgreesWithGeneralEigensolverOnEveryPreset) {
  for (const Preset* p : benchmark_presets()) {
    const Canonical m = canonical_matrices(*p->bicycle.benchmark());
    const Band band = stability_band(m);
    for (double v = 0; v <= 20.0; v += 0.05) {
      // Two real roots that are about to meet are ill-conditioned for any solver (their
      // distance is O(sqrt(eps)) there); skip speeds within 1e-3 of a meeting.
      bool near_meeting = false;
      for (const auto& s : band.structure.segments)
        if (std::isfinite(s.to) && std::abs(v - s.to) < 1e-3) near_meeting = true;
      if (near_meeting) continue;
      EXPECT_LT(max_relative_mismatch(eigen_at(m, v, &band.structure), reference_eigenvalues(m, v)), kTwoAlgorithms)
          << p->name << " v=" << v;
    }
  }
}

TEST(Eigen, EigenvectorsSpanTheNullSpace) {
  for (const Preset* p : benchmark_presets()) {
    const Canonical m = canonical_matrices(*p->bicycle.benchmark());
    for (double v : {0.0, 1.0, 3.3, 5.0, 8.0}) {
      for (const auto& e : eigen_at(m, v).modes) {
        const Eigen::Matrix2cd P =
            m.M.cast<std::complex<double>>() * e.s * e.s + (v * m.C1).cast<std::complex<double>>() * e.s +
            (m.g * m.K0 + v * v * m.K2).cast<std::complex<double>>();
        const Eigen::Vector2cd q(e.lean, e.steer);
        EXPECT_NEAR(std::max(std::abs(q(0)), std::abs(q(1))), 1.0, 1e-15);
        EXPECT_LT((P * q).norm() / P.norm(), 1e-12) << p->name << " v=" << v << " " << mode_name(e.mode);
      }
    }
  }
}

TEST(Eigen, LabelsDoNotDependOnTheOrderOfTheRoots) {
  for (const Preset* p : benchmark_presets()) {
    const Canonical m = canonical_matrices(*p->bicycle.benchmark());
    const ModeStructure st = mode_structure(m);
    for (double v : {0.0, 0.3, 1.0, 4.0, 7.0}) {
      const EigenResult r = eigen_at(m, v, &st);
      std::array<std::complex<double>, 4> s;
      std::array<Mode, 4> want;
      for (int i = 0; i < 4; ++i) {
        s[i] = r.modes[i].s;
        want[i] = r.modes[i].mode;
      }
      std::array<int, 4> perm = {0, 1, 2, 3};
      do {
        std::array<std::complex<double>, 4> shuffled;
        for (int i = 0; i < 4; ++i) shuffled[i] = s[perm[i]];
        const auto got = label_roots(shuffled, &st, v);
        for (int i = 0; i < 4; ++i) EXPECT_EQ(got[i], want[perm[i]]) << p->name << " v=" << v;
      } while (std::next_permutation(perm.begin(), perm.end()));
    }
  }
}

// In the anchor (the highest speed range with one complex pair) the rule is direct: the pair is
// weave, the lower real root castor, the other capsize. Elsewhere labels come by continuity,
// which the sweep tests check.
TEST(Eigen, LabelsFollowTheRuleInTheAnchorOnEveryPreset) {
  for (const Preset* p : benchmark_presets()) {
    const Canonical m = canonical_matrices(*p->bicycle.benchmark());
    const ModeStructure st = mode_structure(m);
    const ModeStructure::Segment* anchor = nullptr;
    for (const auto& seg : st.segments)
      if (seg.pairs == 1) anchor = &seg;
    ASSERT_NE(anchor, nullptr) << p->name;
    EXPECT_EQ(anchor->to, std::numeric_limits<double>::infinity()) << p->name;
    for (double v = anchor->from + 1e-3; v <= 30; v += 0.1) {
      const EigenResult r = eigen_at(m, v, &st);
      std::vector<double> reals;
      for (const auto& e : r.modes) {
        if (e.s.imag() != 0) {
          EXPECT_EQ(e.mode, Mode::weave) << p->name << " v=" << v;
        } else {
          reals.push_back(e.s.real());
        }
      }
      ASSERT_EQ(reals.size(), 2u);
      for (const auto& e : r.modes) {
        if (e.s.imag() != 0) continue;
        EXPECT_EQ(e.mode, e.s.real() == std::min(reals[0], reals[1]) ? Mode::castor : Mode::capsize)
            << p->name << " v=" << v;
      }
    }
  }
}

// Every curve of a fine sweep is continuous: between neighbouring speeds an eigenvalue moves
// at most by |ds/dv| h, and |ds/dv| is bounded away from the meeting points of two roots,
// where it grows like 1/sqrt(v - v_d); the test bounds the jump by 50 h + 3 sqrt(h).
TEST(Sweep, ModeCurvesAreContinuousThroughTheBirthOfTheWeavePair) {
  for (const Preset* p : benchmark_presets()) {
    const Canonical m = canonical_matrices(*p->bicycle.benchmark());
    const double h = 1e-3;
    const Sweep s = sweep(m, speed_range(0, 12, h));
    for (const auto& c : s.curves) {
      if (c.mode == Mode::oscillatory || c.mode == Mode::stable_real || c.mode == Mode::unstable_real) continue;
      for (std::size_t k = 1; k < s.speeds.size(); ++k) {
        const std::complex<double> a(c.re[k - 1], c.im[k - 1]), b(c.re[k], c.im[k]);
        ASSERT_TRUE(std::isfinite(a.real()) && std::isfinite(b.real())) << p->name << " " << mode_name(c.mode);
        EXPECT_LT(std::abs(a - b), 50 * h + 3 * std::sqrt(h))
            << p->name << " " << mode_name(c.mode) << " branch " << c.branch << " at v=" << s.speeds[k];
      }
    }
  }
}

// The sweep takes the labelled roots without eigenvectors and files them by (mode, branch):
// at every speed its curves hold exactly eigen_at's eigenvalues, in eigen_at's order, and its
// stability flag is eigen_at's (every preset, both sides of the weave's birth, exact equality).
TEST(Sweep, EveryPointIsEigenAtsEigenvaluesBitForBit) {
  for (const Preset* p : benchmark_presets()) {
    const Canonical m = canonical_matrices(*p->bicycle.benchmark());
    const ModeStructure st = mode_structure(m);
    const Sweep s = sweep(m, speed_range(0, 12, 0.01), &st);
    for (std::size_t k = 0; k < s.speeds.size(); ++k) {
      const EigenResult r = eigen_at(m, s.speeds[k], &st);
      EXPECT_EQ(s.stable[k], r.stable) << p->name << " v=" << s.speeds[k];
      std::size_t present = 0;
      int branch = 0;
      for (int i = 0; i < 4; ++i) {
        const auto& e = r.modes[i];
        branch = (i > 0 && r.modes[i - 1].mode == e.mode) ? branch + 1 : 0;
        const auto c = std::find_if(s.curves.begin(), s.curves.end(),
                                    [&](const ModeCurve& x) { return x.mode == e.mode && x.branch == branch; });
        ASSERT_NE(c, s.curves.end()) << p->name << " " << mode_name(e.mode) << " " << branch;
        EXPECT_EQ(c->re[k], e.s.real()) << p->name << " v=" << s.speeds[k];
        EXPECT_EQ(c->im[k], e.s.imag()) << p->name << " v=" << s.speeds[k];
      }
      for (const auto& c : s.curves) present += std::isnan(c.re[k]) ? 0 : 1;
      EXPECT_EQ(present, 4U) << p->name << " v=" << s.speeds[k];
    }
    for (std::size_t i = 1; i < s.curves.size(); ++i) {
      const auto &a = s.curves[i - 1], &b = s.curves[i];
      EXPECT_TRUE(a.mode < b.mode || (a.mode == b.mode && a.branch < b.branch)) << p->name;
    }
  }
}

TEST(Sweep, BenchmarkWeaveIsBornFromTheTwoPositiveRealRootsAtRest) {
  const Canonical m = canonical_matrices(test::preset("benchmark"));
  const ModeStructure st = mode_structure(m);
  ASSERT_TRUE(st.weave_birth_speed);
  const auto ref = test::reference()["critical_speeds"]["weave_pair_birth_speed_v_d"];
  EXPECT_NEAR(*st.weave_birth_speed, static_cast<double>(digits(ref["digits40"])), kPublished);
  EXPECT_NEAR(*st.weave_birth_root, static_cast<double>(digits(ref["double_root_40digit"])), 1e-7);
  // At rest the weave is the pair 3.13, 5.53; capsize -3.13, castor -5.53 (by continuity).
  const EigenResult r = eigen_at(m, 0.0, &st);
  for (const auto& e : r.modes) {
    if (e.mode == Mode::weave) {
      EXPECT_GT(e.s.real(), 0);
    } else if (e.mode == Mode::capsize) {
      EXPECT_NEAR(e.s.real(), -3.1316432479065556678, kPublished);
    } else if (e.mode == Mode::castor) {
      EXPECT_NEAR(e.s.real(), -5.530943717653934639, kPublished);
    } else {
      ADD_FAILURE() << mode_name(e.mode);
    }
  }
  // Just below and above the birth speed the two weave roots are close to the double root.
  for (double dv : {-1e-8, 1e-8}) {
    for (const auto& e : eigen_at(m, *st.weave_birth_speed + dv, &st).modes)
      if (e.mode == Mode::weave) {
        EXPECT_NEAR(std::abs(e.s - *st.weave_birth_root), 0, 1e-3);
      }
  }
}

// A design that never has an oscillatory pair gets the honest labels.
TEST(Eigen, AllRealDesignGetsStableRealAndUnstableRealLabels) {
  // At v = 0 every Whipple bicycle has four real roots +-a, +-b; with no structure to lean on
  // (nullptr is replaced by the computed one), check the fallback directly.
  const std::array<std::complex<double>, 4> s = {2.0, -1.0, 1.0, -2.0};
  ModeStructure none;  // no segments at all
  const auto got = label_roots(s, &none, 0.0);
  EXPECT_EQ(got[0], Mode::unstable_real);
  EXPECT_EQ(got[1], Mode::stable_real);
  EXPECT_EQ(got[2], Mode::unstable_real);
  EXPECT_EQ(got[3], Mode::stable_real);
}

}  // namespace
}  // namespace bikestab
