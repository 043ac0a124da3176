#include "studies/nlopt_adapter.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <nlopt.hpp>
#include <optional>

namespace bikestab::studies {

namespace {

std::optional<nlopt_algorithm> algorithm_of(std::string_view name) {
  std::string n;
  for (const char ch : name) n += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  if (n.rfind("NLOPT_", 0) == 0) n.erase(0, 6);
  // By NLopt's own names (nlopt_algorithm_from_string answers -1, not an enumerator, when it
  // knows no such name).
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a)
    if (n == nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a))) return static_cast<nlopt_algorithm>(a);
  return std::nullopt;
}

std::string name_of(nlopt_algorithm a) {
  return nlopt_algorithm_to_string(a);
}

bool needs_gradient(nlopt_algorithm a) {
  const std::string n = name_of(a);
  return n.rfind("LD_", 0) == 0 || n.rfind("GD_", 0) == 0;
}

// The variants that refuse to run without an explicit local optimiser.
bool needs_local_optimiser(nlopt_algorithm a) {
  return a == NLOPT_AUGLAG || a == NLOPT_AUGLAG_EQ || a == NLOPT_G_MLSL || a == NLOPT_G_MLSL_LDS;
}

// One run: counts evaluations, enforces the budget and the stop callback, keeps the first
// exception of the objective to rethrow it after NLopt has unwound.
struct Run {
  Run(const MeritFn& f, const StopFn& s, const MinimiseOptions& o) : merit(f), stop(s), options(o) {}
  const MeritFn& merit;
  const StopFn& stop;
  const MinimiseOptions& options;
  bool gradient = false;
  nlopt::opt* opt = nullptr;
  int evaluations = 0;
  bool budget_spent = false, cancelled = false;
  std::exception_ptr error;
  std::vector<double> probe;

  // false when the run must end (budget, stop, error); `out` is then meaningless.
  bool evaluate(std::span<const double> x, double& out) {
    if (evaluations >= options.max_evaluations) {
      budget_spent = true;
      return false;
    }
    if (stop && stop()) {
      cancelled = true;
      return false;
    }
    ++evaluations;
    out = merit(x);
    return true;
  }

  double call(unsigned n, const double* x, double* grad) {
    try {
      double f = 0;
      if (!evaluate({x, n}, f)) return halt();
      if (grad && gradient) {
        // Forward differences, stepping inwards at the upper bound.
        probe.assign(x, x + n);
        for (unsigned i = 0; i < n; ++i) {
          double h = 1e-7 * (options.upper[i] - options.lower[i]);
          if (probe[i] + h > options.upper[i]) h = -h;
          probe[i] = x[i] + h;
          double fi = 0;
          if (!evaluate(probe, fi)) return halt();
          grad[i] = (fi - f) / h;
          probe[i] = x[i];
        }
      }
      return f;
    } catch (...) {
      error = std::current_exception();
      return halt();
    }
  }

  double halt() {
    opt->force_stop();
    return HUGE_VAL;
  }
};

double trampoline(unsigned n, const double* x, double* grad, void* data) {
  return static_cast<Run*>(data)->call(n, x, grad);
}

void configure_stops(nlopt::opt& o, const MinimiseOptions& options) {
  o.set_maxeval(options.max_evaluations);
  // Off, but allocated: NLopt 2.7.0 copies the absolute tolerances into the local optimiser it
  // makes for *_MLSL and *_AUGLAG and dereferences a null array when they were never set.
  o.set_xtol_abs(0.0);
  if (options.xtol_rel > 0) o.set_xtol_rel(options.xtol_rel);
  if (options.ftol_abs > 0) o.set_ftol_abs(options.ftol_abs);
}

}  // namespace

std::string stop_reason_name(StopReason r) {
  switch (r) {
    case StopReason::max_evaluations:
      return "max_evaluations";
    case StopReason::xtol:
      return "xtol_rel";
    case StopReason::ftol:
      return "ftol_abs";
    case StopReason::converged:
      return "converged";
    case StopReason::roundoff:
      return "roundoff_limited";
    case StopReason::cancelled:
      return "cancelled";
    case StopReason::completed:
      return "completed";
    case StopReason::failed:
      return "failed";
  }
  return "failed";
}

std::string MinimiseOptions::check() const {
  if (!is_algorithm(algorithm)) return "unknown NLopt algorithm '" + algorithm + "'";
  const std::size_t n = x0.size();
  if (n == 0) return "no variables";
  if (lower.size() != n || upper.size() != n) return "bounds and starting point differ in size";
  for (std::size_t i = 0; i < n; ++i) {
    if (!(std::isfinite(lower[i]) && std::isfinite(upper[i]) && lower[i] < upper[i]))
      return "variable " + std::to_string(i) + ": bounds must be finite with lower < upper";
    if (!(x0[i] >= lower[i] && x0[i] <= upper[i]))
      return "variable " + std::to_string(i) + ": the starting point lies outside its bounds";
  }
  if (max_evaluations < 1) return "max_evaluations must be >= 1";
  if (!(xtol_rel >= 0) || !(ftol_abs >= 0)) return "tolerances must be >= 0";
  return {};
}

MinimiseSummary minimise(const MinimiseOptions& options, const MeritFn& merit, const StopFn& stop) {
  MinimiseSummary out;
  if (const std::string problem = options.check(); !problem.empty()) {
    out.message = problem;
    return out;
  }
  const nlopt_algorithm alg = *algorithm_of(options.algorithm);
  const auto n = static_cast<unsigned>(options.x0.size());
  nlopt::opt o(static_cast<nlopt::algorithm>(alg), n);
  Run run(merit, stop, options);
  run.gradient = needs_gradient(alg);
  run.opt = &o;
  o.set_lower_bounds(options.lower);
  o.set_upper_bounds(options.upper);
  o.set_min_objective(trampoline, &run);
  configure_stops(o, options);
  if (needs_local_optimiser(alg)) {
    nlopt::opt local(nlopt::LN_SBPLX, n);
    configure_stops(local, options);
    o.set_local_optimizer(local);
  }

  std::vector<double> x = options.x0;
  double f = HUGE_VAL;
  nlopt::srand(static_cast<unsigned long>(options.seed));
  try {
    o.optimize(x, f);
  } catch (const nlopt::forced_stop&) {
  } catch (const nlopt::roundoff_limited&) {
  } catch (const std::exception& e) {
    if (!run.error) out.message = e.what();
  }
  out.evaluations = run.evaluations;
  if (run.error) std::rethrow_exception(run.error);

  const nlopt::result r = o.last_optimize_result();
  out.nlopt_result = nlopt_result_to_string(static_cast<nlopt_result>(r));
  if (run.cancelled) {
    out.reason = StopReason::cancelled;
    out.message = "cancelled after " + std::to_string(run.evaluations) + " evaluations";
  } else if (run.budget_spent || r == nlopt::MAXEVAL_REACHED) {
    out.reason = StopReason::max_evaluations;
    out.message = "the budget of " + std::to_string(options.max_evaluations) + " evaluations is spent";
  } else if (r == nlopt::XTOL_REACHED) {
    out.reason = StopReason::xtol;
    out.message = "the step in the variables fell below xtol_rel";
  } else if (r == nlopt::FTOL_REACHED) {
    out.reason = StopReason::ftol;
    out.message = "the change of the merit fell below ftol_abs";
  } else if (r == nlopt::SUCCESS || r == nlopt::STOPVAL_REACHED) {
    out.reason = StopReason::converged;
    out.message = "the algorithm reports convergence";
  } else if (r == nlopt::ROUNDOFF_LIMITED) {
    out.reason = StopReason::roundoff;
    out.message = "NLopt stopped on round-off errors; the best point found is kept";
  } else {
    out.reason = StopReason::failed;
    if (out.message.empty()) out.message = "NLopt failed (" + out.nlopt_result + ")";
    out.message = options.algorithm + ": " + out.message;
  }
  return out;
}

bool is_algorithm(std::string_view name) {
  return algorithm_of(name).has_value();
}

bool is_available(std::string_view name) {
  // A probe per algorithm on a 2-D quadratic: an algorithm that is not compiled in refuses
  // any problem with NLOPT_INVALID_ARGS.
  static const std::vector<bool> available = [] {
    std::vector<bool> out;
    auto quadratic = [](unsigned n, const double* x, double* grad, void*) {
      double f = 0;
      for (unsigned i = 0; i < n; ++i) {
        f += (x[i] - 0.3) * (x[i] - 0.3);
        if (grad) grad[i] = 2 * (x[i] - 0.3);
      }
      return f;
    };
    for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) {
      const auto alg = static_cast<nlopt_algorithm>(a);
      nlopt::opt o(static_cast<nlopt::algorithm>(alg), 2);
      o.set_lower_bounds(-1.0);
      o.set_upper_bounds(1.0);
      o.set_min_objective(quadratic, nullptr);
      o.set_maxeval(20);
      o.set_xtol_abs(0.0);
      if (needs_local_optimiser(alg)) {
        nlopt::opt local(nlopt::LN_SBPLX, 2);
        local.set_xtol_rel(1e-4);
        o.set_local_optimizer(local);
      }
      std::vector<double> x = {0.0, 0.0};
      double f = 0;
      bool ok = true;
      try {
        o.optimize(x, f);
      } catch (const std::invalid_argument&) {
        ok = false;
      } catch (const std::exception&) {
        // round-off or failure on the probe: the algorithm exists
      }
      out.push_back(ok);
    }
    return out;
  }();
  const auto a = algorithm_of(name);
  return a && available[static_cast<std::size_t>(*a)];
}

std::string canonical_algorithm(std::string_view name) {
  const auto a = algorithm_of(name);
  return a ? name_of(*a) : std::string(name);
}

std::vector<std::string> algorithm_names() {
  std::vector<std::string> out;
  out.reserve(NLOPT_NUM_ALGORITHMS);
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) out.push_back(name_of(static_cast<nlopt_algorithm>(a)));
  return out;
}

std::string algorithm_description(std::string_view name) {
  const auto a = algorithm_of(name);
  return a ? nlopt_algorithm_name(*a) : "";
}

}  // namespace bikestab::studies
