// The analysis pipeline: one function per result, called by the CLI, the API and the studies
// alike. Every result runs the same stages in order:
//
//   1. read and validate      core/input.h: user input -> Design (done once, at the boundary)
//   2. linearise              Design -> Canonical M, C1, K0, K2 (closed form, or the multibody
//                             model's AD linearisation), in the benchmark convention
//   3. characteristic quartic Canonical -> det(M s^2 + v C1 s + g K0 + v^2 K2) as polynomials in v
//   4. mode structure         where roots meet, the labels' anchor (core/modes.h)
//   5. analysis               eigenvalues at a speed | sweep | exact band (+ sensitivities)
//   6. serialise              core/results_json.h, tagged with the model, the parametrisation
//                             and the convention
//
// analyse_*() return the typed result (stages 2-5); *_json() the serialised one (2-6), the text
// the API answers and `bikestab ... --json` prints, byte for byte.
//
// The cache (a ResultStore in the Workspace) is asked only for what is worth caching, decided
// per result kind from its measured cost (docs/API.md, "The result cache"):
//   linearisation, multibody   cached    ~33 us of AD and Newton, more than a durable write
//   linearisation, closed form not       ~25 ns
//   band (+ sensitivities)     not       ~12 us from the matrices: less than a durable write
//                                        (a multibody band still reuses its cached matrices)
//   eigenvalues at one speed   not       ~0.3 us
//   sweep                      cached    grows with the speeds (~0.7 us a speed, computed and
//                                        written); the page asks for hundreds; one entry per
//                                        request, so a repeated request stores nothing again
//   study result document      not here  ~9.9 MB for a 40,000-point sweep: stored once per
//                                        distinct document with the studies
//                                        (store/studies_store.h), as a repeated study
//                                        computes the same one (only its statistics differ)
// Where a study evaluation and an API request compute the same thing (the linearisation of a
// multibody design) they share its entry.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/band_uncertainty.h"
#include "core/design.h"
#include "core/result_store.h"
#include "core/results_json.h"
#include "core/simulation_input.h"
#include "core/stability.h"
#include "core/sweep.h"
#include "core/turns/map.h"
#include "core/turns/turn_input.h"

namespace bikestab {

// Lookups one analysis made in the store.
struct CacheCounts {
  std::int64_t hits = 0, misses = 0;
};

// The mode structures (stage 4) of the last few designs, keyed by the bits of their matrices,
// so a client asking for one design's eigenvalues at speed after speed pays for it once
// (~3 us, most of the analysis). Thread-safe; what it returns is exactly what would be computed.
class StructureMemo {
 public:
  std::shared_ptr<const ModeStructure> get(const Canonical& m);

 private:
  static constexpr std::size_t kSlots = 16;
  struct Slot {
    std::array<std::uint64_t, 17> key;  // the bits of M, C1, K0, K2 and g
    std::shared_ptr<const ModeStructure> structure;
  };
  std::mutex mutex_;
  std::vector<Slot> slots_;  // oldest first
};

// What an analysis may use beside the design. Both parts are optional.
struct Workspace {
  ResultStore* store = nullptr;  // results worth caching (above)
  StructureMemo* memo = nullptr;
  CacheCounts counts;  // filled in by the analysis
};

// Stage 2. The physical rules were applied when the design was read; a multibody construction
// that still fails is a ValidationError on the field it names.
Canonical linearise(const Design& d, Workspace& ws);

// Stages 2-5.
EigenResult analyse_eigenvalues(const Design& d, double speed, Workspace& ws);
Sweep analyse_sweep(const Design& d, std::span<const double> speeds, Workspace& ws);
struct BandResult {
  Band band;
  // d(v_weave)/dp, d(v_capsize)/dp for the 26 benchmark parameters; benchmark bicycles only.
  std::optional<Sensitivities> sensitivities;
};
BandResult analyse_band(const Design& d, Workspace& ws);

// Stages 2-6.
std::string matrices_json(const Design& d, Workspace& ws);
std::string eigenvalues_json(const Design& d, double speed, Workspace& ws);
std::string sweep_json(const Design& d, std::span<const double> speeds, Workspace& ws);
std::string band_json(const Design& d, Workspace& ws);

// The nonlinear results (core/simulation_results.cpp, docs/SIMULATION.md): always the multibody
// model's nonlinear equations, whatever d.model; d.model gives the linear comparison. Not
// cached (a run is its own request). A state without front contact is a ValidationError on
// "initial".
simulation::Result analyse_simulation(const Design& d, const simulation::Request& r, Workspace& ws);
std::string simulation_json(const Design& d, const simulation::Request& r, Workspace& ws);
simulation::Accelerations analyse_accelerations(const Design& d, const AccelerationsRequest& a);
std::string accelerations_json(const Design& d, const AccelerationsRequest& a);
// The eigenvalue fit of a time series; with a design, the model's eigenvalues at the series'
// mean speed beside it.
simulation::FitResult analyse_fit(const TimeSeries& ts, int order);
std::string fit_json(const TimeSeries& ts, int order, const Design* d, Workspace& ws);
// The band with how sure it is (core/band_uncertainty.h, docs/BICYCLEPARAMETERS.md): computed
// with `options` when given, else first-order when the bicycle's input carried standard
// deviations (Bicycle::uncertainty_given), else not at all (band_json's answer). Asking for it of
// a bicycle without standard deviations, or not in the benchmark parametrisation, is a
// ValidationError on `field`.
struct BandWithUncertainty {
  BandResult band;
  std::optional<BandUncertainty> uncertainty;
};
BandWithUncertainty analyse_band_uncertainty(const Design& d, const std::optional<UncertaintyOptions>& options,
                                             Workspace& ws, const std::string& field = "uncertainty");
std::string band_json(const Design& d, const std::optional<UncertaintyOptions>& options, Workspace& ws,
                      const std::string& field = "uncertainty");

// What every serialised result says it was computed with.
ResultTags tags_of(const Design& d);


// ---- Steady turns (core/turns, docs/TURNS.md) ----
// Through the multibody model whatever the design's model (the closed form has no nonlinear
// equations; a benchmark design is converted by core/multibody/convert.h); the map's lower edge,
// the upright band, comes from linearise(d) and core's exact band. No turn for the inputs (no
// equilibrium, no front contact): ValidationError on the query's field, named as in `fields`.
// A turn is not cached (~0.1 ms); a map is (~0.3 s, ~2,000 turn evaluations): its key is the
// design and the rectangle.
turns::Turn analyse_turn(const Design& d, const turns::TurnQuery& q, Workspace& ws,
                         const turns::TurnFields& fields = {});
std::string turn_json(const Design& d, const turns::TurnQuery& q, Workspace& ws, const turns::TurnFields& fields = {});
turns::TurnMap analyse_turn_map(const Design& d, const turns::MapRequest& r, Workspace& ws);
std::string turn_map_json(const Design& d, const turns::MapRequest& r, Workspace& ws);

}  // namespace bikestab
