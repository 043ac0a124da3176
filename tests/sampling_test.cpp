// Sampled designs and multi-start optimisation (docs/STUDIES.md, "Sampled designs",
// "Multi-start optimisation"): the samplers against their defining properties and SciPy's Sobol
// generator, the statistics against a direct computation and numpy's figures, and the studies
// sharded and merged against a run in one process, bit for bit.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "core/sampling/designs.h"
#include "store/shard_store.h"
#include "store/studies_store.h"
#include "studies/sampled.h"
#include "studies/shard.h"
#include "serve_process.h"
#include "temp_dir.h"
#include <gtest/gtest.h>
#include <httplib.h>

namespace bikestab {
namespace {

using nlohmann::json;
using sampling::Sampler;
using sampling::Sampling;
using test::TempDir;

// SciPy 1.10's scipy.stats.qmc.Sobol(d=26, scramble=False) (Joe and Kuo's new-joe-kuo-6.21201
// direction numbers, 30 bits), its points times 2^32: the first 16, then single points
// (fast_forward(i).random(1)).
constexpr std::uint32_t kSciPyFirst[16][26] = {
    {0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u},
    {2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u, 2147483648u},
    {3221225472u, 1073741824u, 1073741824u, 1073741824u, 3221225472u, 3221225472u, 1073741824u, 3221225472u, 3221225472u, 3221225472u, 3221225472u, 3221225472u, 1073741824u, 1073741824u, 3221225472u, 1073741824u, 3221225472u, 1073741824u, 3221225472u, 1073741824u, 1073741824u, 3221225472u, 1073741824u, 1073741824u, 1073741824u, 3221225472u},
    {1073741824u, 3221225472u, 3221225472u, 3221225472u, 1073741824u, 1073741824u, 3221225472u, 1073741824u, 1073741824u, 1073741824u, 1073741824u, 1073741824u, 3221225472u, 3221225472u, 1073741824u, 3221225472u, 1073741824u, 3221225472u, 1073741824u, 3221225472u, 3221225472u, 1073741824u, 3221225472u, 3221225472u, 3221225472u, 1073741824u},
    {1610612736u, 1610612736u, 2684354560u, 3758096384u, 1610612736u, 536870912u, 1610612736u, 3758096384u, 3758096384u, 2684354560u, 3758096384u, 1610612736u, 1610612736u, 2684354560u, 1610612736u, 3758096384u, 1610612736u, 3758096384u, 3758096384u, 536870912u, 536870912u, 536870912u, 1610612736u, 3758096384u, 3758096384u, 3758096384u},
    {3758096384u, 3758096384u, 536870912u, 1610612736u, 3758096384u, 2684354560u, 3758096384u, 1610612736u, 1610612736u, 536870912u, 1610612736u, 3758096384u, 3758096384u, 536870912u, 3758096384u, 1610612736u, 3758096384u, 1610612736u, 1610612736u, 2684354560u, 2684354560u, 2684354560u, 3758096384u, 1610612736u, 1610612736u, 1610612736u},
    {2684354560u, 536870912u, 3758096384u, 2684354560u, 2684354560u, 3758096384u, 536870912u, 536870912u, 536870912u, 1610612736u, 536870912u, 2684354560u, 536870912u, 3758096384u, 2684354560u, 2684354560u, 2684354560u, 2684354560u, 536870912u, 1610612736u, 1610612736u, 3758096384u, 536870912u, 2684354560u, 2684354560u, 536870912u},
    {536870912u, 2684354560u, 1610612736u, 536870912u, 536870912u, 1610612736u, 2684354560u, 2684354560u, 2684354560u, 3758096384u, 2684354560u, 536870912u, 2684354560u, 1610612736u, 536870912u, 536870912u, 536870912u, 536870912u, 2684354560u, 3758096384u, 3758096384u, 1610612736u, 2684354560u, 536870912u, 536870912u, 2684354560u},
    {805306368u, 1342177280u, 4026531840u, 1879048192u, 2415919104u, 1342177280u, 1879048192u, 4026531840u, 4026531840u, 1342177280u, 2952790016u, 268435456u, 4026531840u, 4026531840u, 3489660928u, 4026531840u, 3489660928u, 3489660928u, 4026531840u, 1342177280u, 805306368u, 2952790016u, 805306368u, 4026531840u, 1879048192u, 268435456u},
    {2952790016u, 3489660928u, 1879048192u, 4026531840u, 268435456u, 3489660928u, 4026531840u, 1879048192u, 1879048192u, 3489660928u, 805306368u, 2415919104u, 1879048192u, 1879048192u, 1342177280u, 1879048192u, 1342177280u, 1342177280u, 1879048192u, 3489660928u, 2952790016u, 805306368u, 2952790016u, 1879048192u, 4026531840u, 2415919104u},
    {4026531840u, 268435456u, 2952790016u, 805306368u, 1342177280u, 2415919104u, 805306368u, 805306368u, 805306368u, 2415919104u, 1879048192u, 3489660928u, 2952790016u, 2952790016u, 268435456u, 2952790016u, 268435456u, 2415919104u, 805306368u, 268435456u, 1879048192u, 1879048192u, 1879048192u, 2952790016u, 805306368u, 3489660928u},
    {1879048192u, 2415919104u, 805306368u, 2952790016u, 3489660928u, 268435456u, 2952790016u, 2952790016u, 2952790016u, 268435456u, 4026531840u, 1342177280u, 805306368u, 805306368u, 2415919104u, 805306368u, 2415919104u, 268435456u, 2952790016u, 2415919104u, 4026531840u, 4026531840u, 4026531840u, 805306368u, 2952790016u, 1342177280u},
    {1342177280u, 805306368u, 1342177280u, 2415919104u, 4026531840u, 1879048192u, 268435456u, 268435456u, 268435456u, 4026531840u, 1342177280u, 1879048192u, 2415919104u, 1342177280u, 2952790016u, 268435456u, 2952790016u, 805306368u, 268435456u, 1879048192u, 268435456u, 2415919104u, 1342177280u, 268435456u, 2415919104u, 4026531840u},
    {3489660928u, 2952790016u, 3489660928u, 268435456u, 1879048192u, 4026531840u, 2415919104u, 2415919104u, 2415919104u, 1879048192u, 3489660928u, 4026531840u, 268435456u, 3489660928u, 805306368u, 2415919104u, 805306368u, 2952790016u, 2415919104u, 4026531840u, 2415919104u, 268435456u, 3489660928u, 2415919104u, 268435456u, 1879048192u},
    {2415919104u, 1879048192u, 268435456u, 3489660928u, 805306368u, 2952790016u, 1342177280u, 3489660928u, 3489660928u, 805306368u, 2415919104u, 2952790016u, 3489660928u, 268435456u, 1879048192u, 1342177280u, 1879048192u, 1879048192u, 3489660928u, 805306368u, 1342177280u, 1342177280u, 268435456u, 1342177280u, 3489660928u, 805306368u},
    {268435456u, 4026531840u, 2415919104u, 1342177280u, 2952790016u, 805306368u, 3489660928u, 1342177280u, 1342177280u, 2952790016u, 268435456u, 805306368u, 1342177280u, 2415919104u, 4026531840u, 3489660928u, 4026531840u, 4026531840u, 1342177280u, 2952790016u, 3489660928u, 3489660928u, 2415919104u, 3489660928u, 1342177280u, 2952790016u},
};
struct SciPyPoint {
  std::uint64_t index;
  std::uint32_t x[26];
};
constexpr SciPyPoint kSciPyLater[] = {
    {100, {1778384896u, 1107296256u, 3321888768u, 3120562176u, 3791650816u, 3187671040u, 100663296u, 2046820352u, 2717908992u, 2986344448u, 1979711488u, 2919235584u, 2046820352u, 3657433088u, 1375731712u, 2113929216u, 2919235584u, 3187671040u, 3590324224u, 1442840576u, 3254779904u, 1711276032u, 33554432u, 2113929216u, 100663296u, 33554432u}},
    {511, {8388608u, 2155872256u, 1753219072u, 3632267264u, 1518338048u, 3766484992u, 3196059648u, 1988100096u, 947912704u, 864026624u, 1468006400u, 3565158400u, 260046848u, 4051697664u, 511705088u, 2776629248u, 2407530496u, 1098907648u, 3883925504u, 562036736u, 2843738112u, 3363831808u, 2776629248u, 3581935616u, 2407530496u, 41943040u}},
    {1000, {943718400u, 415236096u, 2227175424u, 2906652672u, 1203765248u, 3896508416u, 197132288u, 3862953984u, 2151677952u, 297795584u, 364904448u, 1094713344u, 692060160u, 1648361472u, 616562688u, 1589641216u, 3091202048u, 1480589312u, 4257218560u, 3116367872u, 2243952640u, 2361393152u, 4081057792u, 2319450112u, 2503999488u, 3896508416u}},
    {4097, {2149056512u, 4168613888u, 1442316288u, 517472256u, 2855796736u, 184025088u, 896008192u, 1446510592u, 699924480u, 2124939264u, 1482162176u, 2625110016u, 108527616u, 3843555328u, 697827328u, 3340238848u, 2639790080u, 387448832u, 2341994496u, 4144496640u, 740818944u, 1911029760u, 2182610944u, 2714238976u, 54001664u, 2220359680u}},
    {65535, {65536u, 4294901760u, 2421489664u, 3271884800u, 1085997056u, 2344288256u, 2221342720u, 3125346304u, 3844407296u, 703922176u, 739180544u, 308740096u, 4013359104u, 1409875968u, 1977548800u, 2058420224u, 687538176u, 800260096u, 566296576u, 1879244800u, 2432892928u, 1828782080u, 188940288u, 1195573248u, 1257439232u, 2909863936u}},
    {1000000, {113709056u, 1339682816u, 3556216832u, 2870095872u, 2700070912u, 3414765568u, 4169322496u, 72126464u, 1290276864u, 1092644864u, 2741612544u, 3999371264u, 1173458944u, 2290692096u, 2787889152u, 3075608576u, 1902718976u, 1105891328u, 2546462720u, 1641934848u, 172355584u, 1951215616u, 704679936u, 4250087424u, 2779631616u, 160731136u}},
};

TEST(Sobol, UnscrambledPointsAreJoeKuosAsSciPyGivesThem) {
  for (std::uint64_t i = 0; i < 16; ++i)
    for (std::size_t d = 0; d < 26; ++d) EXPECT_EQ(sampling::sobol_bits(i, d), kSciPyFirst[i][d]) << i << " " << d;
  for (const auto& p : kSciPyLater)
    for (std::size_t d = 0; d < 26; ++d) EXPECT_EQ(sampling::sobol_bits(p.index, d), p.x[d]) << p.index << " " << d;
}

// The number of points of `u` in each elementary interval of [0,1)^2 with 2^k1 x 2^k2 boxes.
void expect_one_per_box(const std::vector<std::vector<double>>& u, std::size_t d1, std::size_t d2, int m) {
  for (int k1 = 0; k1 <= m; ++k1) {
    const int k2 = m - k1;
    std::vector<int> count(std::size_t{1} << m, 0);
    for (const auto& p : u) {
      const auto a = static_cast<std::size_t>(std::ldexp(p[d1], k1));
      const auto b = static_cast<std::size_t>(std::ldexp(p[d2], k2));
      ++count[(a << k2) | b];
    }
    EXPECT_EQ(std::count(count.begin(), count.end(), 1), static_cast<long>(count.size()))
        << "dimensions " << d1 << ", " << d2 << ": " << k1 << " + " << k2;
  }
}

TEST(Sobol, ScrambledBlocksKeepTheNetProperty) {
  constexpr int m = 10;  // the first 1024 points
  for (const std::uint64_t seed : {0ULL, 1ULL, 12345ULL}) {
    const Sampler s(Sampling::sobol, 26, 1 << m, seed);
    std::vector<std::vector<double>> u;
    for (std::uint64_t i = 0; i < (1U << m); ++i) u.push_back(s.point(i));
    // Every dimension alone: a (0, m, 1)-net, one point in each of the 2^m intervals.
    for (std::size_t d = 0; d < 26; ++d) {
      std::set<std::size_t> strata;
      for (const auto& p : u) strata.insert(static_cast<std::size_t>(std::ldexp(p[d], m)));
      EXPECT_EQ(strata.size(), std::size_t{1} << m) << "dimension " << d;
    }
    // The first two dimensions: a (0, m, 2)-net, as the unscrambled sequence's.
    expect_one_per_box(u, 0, 1, m);
    // Scrambled: not the unscrambled points, and another seed gives others.
    EXPECT_NE(s.point(0)[0], 0.0);
    EXPECT_NE(Sampler(Sampling::sobol, 2, 16, seed + 1).point(3), s.point(3));
  }
}

TEST(Sobol, OwenScrambleIsANestedPermutationOfTheDigits) {
  // Bit k (from the top) of a scrambled value depends only on bits 0..k: two values sharing
  // their top k bits share them scrambled too, and the map is one to one on 16-bit prefixes.
  for (const std::uint32_t seed : {0U, 7U, 0xdeadbeefU}) {
    std::set<std::uint32_t> images;
    for (std::uint32_t x = 0; x < (1U << 16); ++x) {
      const std::uint32_t y = sampling::owen_scramble(x << 16, seed) >> 16;
      images.insert(y);
      EXPECT_EQ(sampling::owen_scramble((x << 16) | 0xffffU, seed) >> 16, y);
    }
    EXPECT_EQ(images.size(), std::size_t{1} << 16);
  }
}

TEST(LatinHypercube, EachStratumOfEachAxisHoldsOnePoint) {
  for (const std::uint64_t n : {1ULL, 2ULL, 37ULL, 1000ULL, 4096ULL, 100001ULL}) {
    const Sampler s(Sampling::lhs, 5, n, 99);
    std::vector<std::vector<bool>> hit(5, std::vector<bool>(n, false));
    for (std::uint64_t i = 0; i < n; ++i) {
      const auto u = s.point(i);
      for (std::size_t d = 0; d < 5; ++d) {
        ASSERT_GE(u[d], 0.0);
        ASSERT_LT(u[d], 1.0);
        const auto k = static_cast<std::uint64_t>(u[d] * static_cast<double>(n));
        ASSERT_LT(k, n);
        EXPECT_FALSE(hit[d][k]) << "n " << n << ", axis " << d << ", stratum " << k << " twice";
        hit[d][k] = true;
      }
    }
  }
}

TEST(LatinHypercube, SameSeedSameDesignsAnotherSeedOthers) {
  const Sampler a(Sampling::lhs, 3, 500, 5), b(Sampling::lhs, 3, 500, 5), c(Sampling::lhs, 3, 500, 6);
  int differ = 0;
  for (std::uint64_t i = 0; i < 500; ++i) {
    EXPECT_EQ(a.point(i), b.point(i));
    differ += a.point(i) != c.point(i);
  }
  EXPECT_GT(differ, 490);
  // The axes are permuted independently (not the identity, not all alike).
  int same = 0;
  for (std::uint64_t i = 0; i < 500; ++i)
    same += static_cast<int>(a.point(i)[0] * 500) == static_cast<int>(a.point(i)[1] * 500);
  EXPECT_LT(same, 20);
}

TEST(SampleStatistics, NumpysFiguresForASmallVector) {
  // numpy 1.24: np.mean, np.std(ddof=1), np.quantile(x, [.05, .25, .5, .75, .95]) of [1, 2, 3, 4, 10].
  const json d = studies::describe_values({10, 2, 3, 1, 4});
  EXPECT_DOUBLE_EQ(d["mean"].get<double>(), 4.0);
  EXPECT_NEAR(d["std"].get<double>(), 3.5355339059327378, 1e-15);
  EXPECT_EQ(d["min"], 1.0);
  EXPECT_EQ(d["max"], 10.0);
  EXPECT_NEAR(d["quantiles"]["0.05"].get<double>(), 1.2, 1e-15);
  EXPECT_NEAR(d["quantiles"]["0.25"].get<double>(), 2.0, 1e-15);
  EXPECT_NEAR(d["quantiles"]["0.5"].get<double>(), 3.0, 1e-15);
  EXPECT_NEAR(d["quantiles"]["0.75"].get<double>(), 4.0, 1e-15);
  EXPECT_NEAR(d["quantiles"]["0.95"].get<double>(), 8.8, 1e-14);
  EXPECT_TRUE(studies::describe_values({})["mean"].is_null());
  EXPECT_TRUE(studies::describe_values({3})["std"].is_null());
}

json sample_spec_json(const std::string& method, int designs, int seed) {
  return {{"kind", "sample"},
          {"base", {{"preset", "benchmark"}}},
          {"sample",
           {{"variables", {{"c", {{"min", 0.0}, {"max", 0.15}}}, {"lam", {{"min", 0.2}, {"max", 0.45}}},
                           {"w", {{"min", 0.9}, {"max", 1.2}}}}},
            {"sampling", method},
            {"designs", designs},
            {"seed", seed},
            {"best", 5}}}};
}

json multistart_spec_json(const std::string& method, int starts, int seed) {
  return {{"kind", "multistart"},
          {"base", {{"preset", "benchmark"}}},
          {"multistart",
           {{"variables", {{"c", {{"min", 0.0}, {"max", 0.15}}}, {"lam", {{"min", 0.2}, {"max", 0.45}}}}},
            {"algorithm", "LN_SBPLX"},
            {"max_evaluations", 60},
            {"starts", starts},
            {"sampling", method},
            {"seed", seed}}}};
}

json run_in_one(const studies::StudySpec& spec) {
  json r = studies::result_to_json(spec, studies::run_study(spec, {}));
  r.erase("statistics");
  return r;
}

TEST(SampleStudy, StatisticsAndBestAreThoseOfItsPoints) {
  for (const char* method : {"sobol", "lhs"}) {
    const auto spec = studies::parse_study_spec(sample_spec_json(method, 400, 3));
    const json r = run_in_one(spec);
    const json& points = r["points"];
    ASSERT_EQ(points.size(), 400U);
    // Direct computation from the points: a second pass over the documents, long double sums.
    long double sum = 0, sum2 = 0;
    int stable = 0, realisable = 0;
    std::vector<std::pair<double, int>> ranked;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const json& p = points[i];
      if (!p["realisable"].get<bool>()) continue;
      ++realisable;
      const double L = p["stable_range"].get<double>();
      sum += L;
      sum2 += static_cast<long double>(L) * L;
      stable += L > 0;
      ranked.emplace_back(-L, static_cast<int>(i));
      // The design's values: min + (max - min) u of the unit point, the variables in the order of
      // the 26 parameters (w, c, lam).
      const auto u = Sampler(std::string(method) == "lhs" ? Sampling::lhs : Sampling::sobol, 3, 400, 3).point(i);
      EXPECT_EQ(p["values"]["c"].get<double>(), 0.0 + 0.15 * u[1]);
      EXPECT_EQ(p["values"]["w"].get<double>(), 0.9 + (1.2 - 0.9) * u[0]);
    }
    const json& s = r["summary"];
    EXPECT_EQ(s["designs"], 400);
    EXPECT_EQ(s["realisable"], realisable);
    EXPECT_EQ(s["self_stable"], stable);
    EXPECT_DOUBLE_EQ(s["fraction_self_stable"].get<double>(), stable / 400.0);
    const json& sr = s["objectives"]["stable_range"];
    const long double n = realisable;
    const auto mean = static_cast<double>(sum / n);
    const auto sd = static_cast<double>(std::sqrt((sum2 - sum * sum / n) / (n - 1)));
    EXPECT_NEAR(sr["mean"].get<double>(), mean, 1e-12 * std::abs(mean));
    EXPECT_NEAR(sr["std"].get<double>(), sd, 1e-10 * sd);
    // The median by nth_element (an even count: the mean of the two middle values).
    std::vector<double> v;
    for (const auto& [negL, i] : ranked) v.push_back(-negL);
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    const double upper = v[v.size() / 2];
    const double lower = *std::max_element(v.begin(), v.begin() + v.size() / 2);
    ASSERT_EQ(v.size() % 2, 0U);
    EXPECT_NEAR(sr["quantiles"]["0.5"].get<double>(), (lower + upper) / 2, 1e-15);
    // The best five: the longest stable ranges, the earlier design first among equals.
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    ASSERT_EQ(r["best"].size(), 5U);
    for (std::size_t k = 0; k < 5; ++k) {
      EXPECT_EQ(r["best"][k]["design"], ranked[k].second);
      json p = r["best"][k];
      p.erase("design");
      EXPECT_EQ(p, points[static_cast<std::size_t>(ranked[k].second)]);
    }
  }
}

TEST(SampleStudy, SameSeedSameStudyAnotherSeedAnother) {
  const auto a = run_in_one(studies::parse_study_spec(sample_spec_json("sobol", 64, 11)));
  EXPECT_EQ(a.dump(), run_in_one(studies::parse_study_spec(sample_spec_json("sobol", 64, 11))).dump());
  EXPECT_NE(a["points"], run_in_one(studies::parse_study_spec(sample_spec_json("sobol", 64, 12)))["points"]);
}

TEST(MultistartStudy, TheBestIsTheBestOfTheRunsAndEachRunIsAnOptimisationFromItsStart) {
  const auto spec = studies::parse_study_spec(multistart_spec_json("sobol", 6, 4));
  const json r = run_in_one(spec);
  ASSERT_EQ(r["runs"].size(), 6U);
  double best = -1;
  int best_run = -1, evaluations = 0;
  for (const json& run : r["runs"]) {
    evaluations += run["evaluations"].get<int>();
    if (run["best"]["feasible"].get<bool>() && run["best"]["objective"].get<double>() > best) {
      best = run["best"]["objective"].get<double>();
      best_run = run["run"].get<int>();
    }
  }
  EXPECT_EQ(r["best_run"], best_run);
  EXPECT_EQ(r["best"]["objective"].get<double>(), best);
  EXPECT_EQ(r["evaluations"], evaluations);
  // Run 2 is the optimisation of kind "optimise" that starts at its start with seed 4 + 2.
  const json& run = r["runs"][2];
  json o = multistart_spec_json("sobol", 6, 4);
  o["kind"] = "optimise";
  o["optimise"] = o["multistart"];
  o.erase("multistart");
  o["optimise"].erase("starts");
  o["optimise"].erase("sampling");
  o["optimise"]["seed"] = 6;
  o["base"]["overrides"] = run["start"];
  const json single = run_in_one(studies::parse_study_spec(o));
  EXPECT_EQ(single["best"]["objective"], run["best"]["objective"]);
  EXPECT_EQ(single["best"]["variables"], run["best"]["variables"]);
  EXPECT_EQ(single["evaluations"], run["evaluations"]);
  // Same seed, same study.
  EXPECT_EQ(r.dump(), run_in_one(studies::parse_study_spec(multistart_spec_json("sobol", 6, 4))).dump());
}

// Shards of `doc` run in this process into files, shard 1 interrupted after `stop_after` items
// and resumed; the merged document (without statistics).
json sharded(const json& doc, int n, int stop_after) {
  TempDir dir;
  const auto spec = studies::parse_study_spec(doc, studies::kMaxShardedGridPoints);
  std::vector<std::string> files;
  for (int k = 0; k < n; ++k) {
    files.push_back(dir.file("shard-" + std::to_string(k) + ".db"));
    store::ShardFile f(files.back());
    studies::ShardRunOptions o;
    o.commit_every = std::chrono::milliseconds(0);
    int done = 0;
    if (k == 1) {
      o.cancelled = [&] { return done >= stop_after; };
      o.on_progress = [&](const studies::Progress&) { ++done; };
      const auto first = studies::run_shard(spec, {k, n}, f, o);
      EXPECT_FALSE(first.complete);
      o = {};
    }
    const auto report = studies::run_shard(spec, {k, n}, f, o);
    EXPECT_TRUE(report.complete);
    if (k == 1) {
      EXPECT_EQ(report.resumed_at, stop_after);
    }
  }
  const auto m = studies::merge_shards(files, dir.file("out.db"));
  store::StudiesStore out(dir.file("out.db"));
  json r = json::parse(*out.result(m.study));
  r.erase("statistics");
  return r;
}

TEST(ShardedSampledStudies, EqualTheRunInOneProcessBitForBit) {
  for (const char* method : {"sobol", "lhs"}) {
    const json doc = sample_spec_json(method, 203, 8);
    const json one = run_in_one(studies::parse_study_spec(doc));
    EXPECT_EQ(sharded(doc, 4, 7).dump(), one.dump()) << method;
    const json ms = multistart_spec_json(method, 7, 2);
    EXPECT_EQ(sharded(ms, 3, 1).dump(), run_in_one(studies::parse_study_spec(ms)).dump()) << method;
    // Block-cyclic shards of several blocks (R = 4 blocks of 150 designs a shard), shard 1 stopped
    // inside its third block: the statistics and best designs over the items in item order.
    const json many = sample_spec_json(method, 1200, 8);
    ASSERT_EQ(studies::shard_rounds(1200, 2), 4);
    EXPECT_EQ(sharded(many, 2, 400).dump(), run_in_one(studies::parse_study_spec(many)).dump()) << method;
  }
}

TEST(SampledStudySpecs, BrokenFieldsAreNamed) {
  auto fields = [](const json& doc) {
    std::vector<std::string> out;
    try {
      studies::parse_study_spec(doc);
    } catch (const ValidationError& e) {
      for (const auto& err : e.errors()) out.push_back(err.field);
    }
    return out;
  };
  json s = sample_spec_json("halton", 50000, -1);
  EXPECT_EQ(fields(s), (std::vector<std::string>{"sample.sampling", "sample.designs", "sample.seed"}));
  json m = multistart_spec_json("sobol", 1000, 0);
  m["multistart"]["max_evaluations"] = 1000;  // 10^6 evaluations in one process
  EXPECT_EQ(fields(m), std::vector<std::string>{"multistart.starts"});
  m["multistart"].erase("starts");
  EXPECT_EQ(fields(m), std::vector<std::string>{"multistart.starts"});
  json both = sample_spec_json("sobol", 10, 0);
  both["sweep"] = json::object();
  EXPECT_EQ(fields(both), std::vector<std::string>{"sweep"});
  // The bounds need not hold the base design (unlike "optimise"): the runs start elsewhere.
  json far = multistart_spec_json("lhs", 2, 0);
  far["multistart"]["variables"]["c"] = {{"min", 0.1}, {"max", 0.2}};
  EXPECT_TRUE(fields(far).empty());
}

// POST /api/v1/studies takes the new kinds through the same spec reader; the served result is
// the one the runner gives in one process (statistics aside).
TEST(SampledStudiesApi, PostedSampleAndMultistartRunAndBadSpecsAreNamed) {
  TempDir dir;
  test::ServeProcess srv(dir.file("api.db"), dir.file("serve.log"));
  ASSERT_GT(srv.port(), 0);
  httplib::Client client("127.0.0.1", srv.port());
  for (const json& doc : {sample_spec_json("lhs", 120, 5), multistart_spec_json("sobol", 4, 9)}) {
    auto posted = client.Post("/api/v1/studies", doc.dump(), "application/json");
    ASSERT_TRUE(posted);
    ASSERT_EQ(posted->status, 202) << posted->body;
    const std::string self = json::parse(posted->body)["links"]["self"];
    json status;
    for (int i = 0; i < 600; ++i) {
      auto got = client.Get(self.c_str());
      ASSERT_TRUE(got && got->status == 200);
      status = json::parse(got->body);
      if (status["status"] != "queued" && status["status"] != "running") break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_EQ(status["status"], "succeeded") << status.dump();
    EXPECT_EQ(status["kind"], doc["kind"]);
    EXPECT_EQ(status["progress"]["done"], status["progress"]["total"]);
    EXPECT_FALSE(status["best"].is_null());
    auto result = client.Get((self + "/result").c_str());
    ASSERT_TRUE(result && result->status == 200);
    json r = json::parse(result->body);
    r.erase("statistics");
    EXPECT_EQ(r.dump(), run_in_one(studies::parse_study_spec(doc)).dump());
  }
  json bad = sample_spec_json("sobol", 50000, 0);  // above a request's 40,000 designs
  bad["sample"]["variables"]["zz"] = {{"min", 0}, {"max", 1}};
  auto refused = client.Post("/api/v1/studies", bad.dump(), "application/json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 422);
  const json problem = json::parse(refused->body);
  std::set<std::string> fields;
  for (const auto& e : problem["errors"]) fields.insert(e["field"].get<std::string>());
  EXPECT_EQ(fields, (std::set<std::string>{"sample.designs", "sample.variables.zz"}));
}

}  // namespace
}  // namespace bikestab
