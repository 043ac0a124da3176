// The one table of input limits, the same over the CLI, the API and the studies (docs/API.md,
// "Limits"). The input boundary (core/input.h) enforces each with one message wherever the
// input comes from; the server adds what only HTTP has (body size, nesting).
#pragma once

#include <cstddef>

namespace bikestab::limits {

// Forward speeds, m/s: 0 <= v <= kMaxSpeed.
inline constexpr double kMaxSpeed = 100.0;
// Speeds of one sweep. 20,000 speeds cost ~8 ms to analyse and ~3.5 MB of JSON.
inline constexpr std::size_t kMaxSweepSpeeds = 20'000;
// Grid points of one study sweep (the product of its axes' lengths).
inline constexpr std::size_t kMaxGridPoints = 40'000;
// A sweep run in shards (`bikestab study run --shard K/N`, docs/STUDIES.md "Sharding"): the
// limits are per shard, each shard one process with its own file. A shard evaluates at most
// kMaxShardItems grid points (as many as one optimisation's evaluations), and the whole grid has
// at most kMaxShardedGridPoints (the merged result holds every point, ~250 bytes each). The API
// never takes a sharded study: a request keeps kMaxGridPoints.
inline constexpr std::size_t kMaxShardItems = 100'000;
inline constexpr std::size_t kMaxShardedGridPoints = 1'000'000;
// Evaluations of one optimisation.
inline constexpr int kMaxEvaluations = 100'000;
// Runs of a multi-start optimisation (each at most kMaxEvaluations; in one process all runs
// together at most kMaxEvaluations, in shards each shard's runs at most kMaxEvaluations).
inline constexpr std::size_t kMaxStarts = 10'000;
// Characters of a study's name.
inline constexpr std::size_t kMaxNameLength = 200;
// A request body, or a bicycle / study file read by the CLI, in bytes.
inline constexpr std::size_t kMaxInputBytes = 256 * 1024;
// Nesting of JSON input.
inline constexpr int kMaxJsonDepth = 32;

// A nonlinear simulation (docs/SIMULATION.md): one request should hold a worker for about a second
// at most. One right-hand side costs ~3 us; the integrator stops at kMaxSimulationEvaluations
// (~1 s) and says so, whatever the duration, speed and tolerance.
inline constexpr double kMaxSimulationDuration = 30.0;   // s
inline constexpr double kMinSampleInterval = 1e-3;       // s
inline constexpr std::size_t kMaxSimulationSamples = 10'001;
inline constexpr double kMinSimulationTolerance = 1e-12;
inline constexpr double kMaxSimulationTolerance = 1e-4;
inline constexpr long kMaxSimulationEvaluations = 300'000;
// Rows of a time series for the eigenvalue fit.
inline constexpr std::size_t kMaxFitSamples = 20'000;

}  // namespace bikestab::limits

namespace bikestab::limits {
// Steady turns (core/turns, docs/TURNS.md): speeds 0 < v <= kMaxTurnSpeed, leans
// |phi| <= kMaxTurnLeanDeg, radii |R| >= kMinTurnRadius. A map's rectangle: speeds within
// [kMinMapSpeed, kMaxMapSpeed] and leans up to kMaxMapLeanDeg (~2,000 turn evaluations for the
// benchmark bicycle over the defaults; docs/BENCHMARKS.md).
inline constexpr double kMaxTurnSpeed = 30.0;
inline constexpr double kMaxTurnLeanDeg = 60.0;
inline constexpr double kMinTurnRadius = 0.5;
inline constexpr double kMinMapSpeed = 0.1;
inline constexpr double kMaxMapSpeed = 20.0;
inline constexpr double kMaxMapLeanDeg = 45.0;
}  // namespace bikestab::limits
