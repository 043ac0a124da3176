// The NLopt adapter: the only file that includes nlopt.hpp. A typed minimiser over a box,
// with the objective as a std::function; no void*, no NLopt types, no globals leak out.
//
// Every NLopt algorithm can be named. Algorithms that need a gradient (LD_*, GD_*) get one by
// forward differences through the same objective, so each difference quotient costs one more
// evaluation and is counted like any other. Algorithms that need a local optimiser (AUGLAG*,
// G_MLSL*) get LN_SBPLX with the same tolerances. Stochastic algorithms are seeded with
// nlopt::srand(seed) on the calling thread just before they run (NLopt's generator is
// thread-local), so a run is a function of its options alone.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace bikestab::studies {

enum class StopReason {
  max_evaluations,  // the evaluation budget is spent
  xtol,             // the step in the variables fell below xtol_rel
  ftol,             // the change of the merit fell below ftol_abs
  converged,        // the algorithm's own success criterion (NLOPT_SUCCESS)
  roundoff,         // NLopt stopped on round-off (it keeps the best point)
  cancelled,        // the stop callback asked for it
  completed,        // a sweep computed every grid point
  failed,           // NLopt failed (message says why)
};
std::string stop_reason_name(StopReason r);

struct MinimiseOptions {
  std::string algorithm;  // e.g. "LN_SBPLX" (an "NLOPT_" prefix is accepted)
  std::vector<double> lower, upper, x0;
  int max_evaluations = 1000;  // counted by the adapter, difference quotients included
  std::uint64_t seed = 0;
  double xtol_rel = 1e-8;  // 0: off
  double ftol_abs = 0;     // 0: off
  // Empty when the options are usable; else what is wrong.
  std::string check() const;
};

struct MinimiseSummary {
  StopReason reason = StopReason::failed;
  std::string nlopt_result;  // NLopt's own code, e.g. "MAXEVAL_REACHED"
  std::string message;       // why it stopped, in words
  int evaluations = 0;
};

// The objective: the merit of x (smaller is better). `stop` is asked before every evaluation;
// when it returns true the run ends with StopReason::cancelled.
using MeritFn = std::function<double(std::span<const double> x)>;
using StopFn = std::function<bool()>;

MinimiseSummary minimise(const MinimiseOptions& options, const MeritFn& merit, const StopFn& stop);

// True for the name of an NLopt algorithm this build knows ("LN_SBPLX", "NLOPT_GN_ISRES").
bool is_algorithm(std::string_view name);
// False for an algorithm this build of the library does not provide (Debian's libnlopt has no
// StoGO or AGS, which need its C++ part, and no LD_LBFGS_NOCEDAL): found once, by a probe run.
bool is_available(std::string_view name);
// The canonical form of a valid name ("nlopt_ln_sbplx" -> "LN_SBPLX").
std::string canonical_algorithm(std::string_view name);
// Every algorithm name, for error messages and docs.
std::vector<std::string> algorithm_names();
// NLopt's description, e.g. "Subplex (local, no-derivative)".
std::string algorithm_description(std::string_view name);

}  // namespace bikestab::studies
