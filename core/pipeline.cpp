#include "core/pipeline.h"

#include <bit>
#include <charconv>
#include <stdexcept>
#include <cmath>
#include <numbers>

#include "core/design_key.h"
#include "core/json_writer.h"
#include "core/multibody/convert.h"
#include "core/multibody/linearise.h"
#include "core/multibody/equilibrium.h"
#include "core/multibody/sevilla.h"
#include "core/turns/turn_json.h"

namespace bikestab {

namespace {

// The cache kinds (core/design_key.h): part of every key.
constexpr std::string_view kLinearisationKind = "linearisation";
constexpr std::string_view kSweepKind = "sweep";

// ---- Stage 2 ----

// Every route ends in the benchmark convention (q = [phi, delta], Meijaard et al. 2007):
//   benchmark + closed-form   canonical_matrices
//   benchmark + multibody     bodies from the 26 numbers, AD linearisation of the nonlinear model
//   sevilla   + multibody     bodies from the sevilla numbers, AD linearisation
//   sevilla   + closed-form   converted to the 26 numbers, then canonical_matrices
Canonical compute_linearisation(const Design& d) {
  if (const Params* p = d.bicycle.benchmark()) {
    if (d.model == Model::multibody) return multibody::linearise(multibody::model_from_benchmark(*p));
    return canonical_matrices(*p);
  }
  const auto& s = std::get<multibody::SevillaParams>(d.bicycle.params);
  if (d.model == Model::multibody) return multibody::linearise(multibody::model_from_sevilla(s));
  return canonical_matrices(multibody::benchmark_from_sevilla(s));
}

// The 17 numbers of the matrices as text, each in its shortest round-trip form: read back bit
// for bit.
std::string canonical_to_text(const Canonical& m) {
  std::string out;
  for (const Mat2<double>* A : {&m.M, &m.C1, &m.K0, &m.K2})
    for (int i = 0; i < 4; ++i) {
      append_shortest(out, (*A)(i / 2, i % 2));
      out += ' ';
    }
  append_shortest(out, m.g);
  return out;
}

std::optional<Canonical> canonical_from_text(const std::string& text) {
  Canonical m;
  const char* at = text.data();
  const char* end = at + text.size();
  auto next = [&](double& x) {
    while (at < end && *at == ' ') ++at;
    const auto r = std::from_chars(at, end, x);
    at = r.ptr;
    return r.ec == std::errc();
  };
  for (Mat2<double>* A : {&m.M, &m.C1, &m.K0, &m.K2})
    for (int i = 0; i < 4; ++i)
      if (!next((*A)(i / 2, i % 2))) return std::nullopt;
  if (!next(m.g) || at != end) return std::nullopt;
  return m;
}

// The value stored under `key`, or `compute()` stored there, counting the lookup.
template <class Compute>
std::string through_store(Workspace& ws, StoreKey key, Compute&& compute) {
  if (auto hit = ws.store->find(key)) {
    ++ws.counts.hits;
    return std::move(*hit);
  }
  ++ws.counts.misses;
  std::string value = compute();
  ws.store->put(std::move(key), value);
  return value;
}

std::shared_ptr<const ModeStructure> structure_of(const Canonical& m, Workspace& ws) {
  if (ws.memo) return ws.memo->get(m);
  return std::make_shared<const ModeStructure>(mode_structure(m));
}

}  // namespace

std::shared_ptr<const ModeStructure> StructureMemo::get(const Canonical& m) {
  // The bits of the 17 numbers: equal keys are exactly equal matrices (0 and -0 differ).
  std::array<std::uint64_t, 17> key;
  std::size_t k = 0;
  for (const Mat2<double>* A : {&m.M, &m.C1, &m.K0, &m.K2})
    for (int i = 0; i < 4; ++i) key[k++] = std::bit_cast<std::uint64_t>((*A)(i / 2, i % 2));
  key[k] = std::bit_cast<std::uint64_t>(m.g);
  {
    std::lock_guard lock(mutex_);
    for (const Slot& s : slots_)
      if (s.key == key) return s.structure;
  }
  auto structure = std::make_shared<const ModeStructure>(mode_structure(m));  // outside the lock
  std::lock_guard lock(mutex_);
  if (slots_.size() == kSlots) slots_.erase(slots_.begin());
  slots_.push_back({key, structure});
  return structure;
}

Canonical linearise(const Design& d, Workspace& ws) {
  if (d.model != Model::multibody || !ws.store) return compute_linearisation(d);
  const std::string text =
      through_store(ws, design_key(kLinearisationKind, d), [&] { return canonical_to_text(compute_linearisation(d)); });
  if (auto m = canonical_from_text(text)) return *m;
  throw std::runtime_error("the result store holds a malformed linearisation");
}

EigenResult analyse_eigenvalues(const Design& d, double speed, Workspace& ws) {
  const Canonical m = linearise(d, ws);
  const CharPoly p = char_poly(m);
  const auto structure = structure_of(m, ws);
  return eigen_at(m, p, speed, structure.get());
}

Sweep analyse_sweep(const Design& d, std::span<const double> speeds, Workspace& ws) {
  const Canonical m = linearise(d, ws);
  return sweep(m, std::vector<double>(speeds.begin(), speeds.end()));
}

BandResult analyse_band(const Design& d, Workspace& ws) {
  BandResult r{stability_band(linearise(d, ws)), std::nullopt};
  if (const Params* p = d.bicycle.benchmark()) r.sensitivities = band_sensitivities(*p, r.band);
  return r;
}

ResultTags tags_of(const Design& d) {
  return {model_name(d.model), parametrisation_name(d.bicycle.parametrisation())};
}

std::string matrices_json(const Design& d, Workspace& ws) {
  const ResultTags tags = tags_of(d);
  return result_text(linearise(d, ws), &tags);
}

std::string eigenvalues_json(const Design& d, double speed, Workspace& ws) {
  const ResultTags tags = tags_of(d);
  return result_text(analyse_eigenvalues(d, speed, ws), &tags);
}

std::string sweep_json(const Design& d, std::span<const double> speeds, Workspace& ws) {
  auto compute = [&] {
    const ResultTags tags = tags_of(d);
    return result_text(analyse_sweep(d, speeds, ws), &tags);
  };
  if (!ws.store) return compute();
  return through_store(ws, design_key(kSweepKind, d, speeds), compute);
}

std::string band_json(const Design& d, Workspace& ws) {
  const ResultTags tags = tags_of(d);
  const BandResult r = analyse_band(d, ws);
  return result_text(r.band, r.sensitivities ? &*r.sensitivities : nullptr, &tags);
}


// ---- Steady turns ----

namespace {

constexpr std::string_view kTurnMapKind = "turn-map";

multibody::Whipple whipple_of(const Design& d) {
  if (const Params* p = d.bicycle.benchmark()) return multibody::model_from_benchmark(*p);
  return multibody::model_from_sevilla(std::get<multibody::SevillaParams>(d.bicycle.params));
}

std::string number_text(double x) {
  std::string s;
  append_shortest(s, x);
  return s;
}

nlohmann::json tagged(nlohmann::json j, std::string_view kind, const Design& d) {
  const ResultTags tags = tags_of(d);
  j["kind"] = kind;
  j["model"] = "multibody";  // turns always use the nonlinear multibody equations
  j["design_model"] = tags.model;
  j["parametrisation"] = tags.parametrisation;
  j["convention"] = "benchmark";
  return j;
}

}  // namespace

turns::Turn analyse_turn(const Design& d, const turns::TurnQuery& q, Workspace& ws, const turns::TurnFields& fields) {
  const multibody::Whipple m = whipple_of(d);
  const double lean_deg = q.lean_deg != 0 ? q.lean_deg : q.lean * 180 / std::numbers::pi;
  try {
    switch (q.by) {
      case turns::TurnBy::lean:
        return turns::solve_turn(m, *q.speed, q.lean);
      case turns::TurnBy::radius:
        return turns::solve_turn_radius(m, *q.speed, q.radius);
      case turns::TurnBy::hands_free: {
        const double pitch = multibody::equilibrium_pitch(m);
        if (q.speed) {
          const turns::Turn t = turns::solve_turn(m, *q.speed, q.lean);
          return turns::hands_free_at(m, q.lean, t.steer, *q.speed, pitch);
        }
        // Continued in lean from the capsize speed, where the hands-free family meets upright.
        const Band band = stability_band(linearise(d, ws));
        if (!band.capsize_speed)
          throw turns::NoTurn("the bicycle has no capsize speed, where hands-free turns meet upright running");
        const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(lean_deg))));
        double v = *band.capsize_speed, steer = 0, p = pitch;
        turns::Turn t;
        for (int k = 1; k <= steps; ++k) {
          const double l = q.lean * k / steps;
          if (k == 1) steer = turns::solve_turn(m, v, l).steer;
          t = turns::hands_free_at(m, l, steer, v, p);
          v = t.speed;
          steer = t.steer * (k + 1) / k;
          p = t.pitch;
        }
        return t;
      }
    }
  } catch (const turns::NoTurn& e) {
    if (q.by == turns::TurnBy::radius) throw ValidationError({{fields.radius, number_text(q.radius), e.what()}});
    throw ValidationError({{fields.lean, number_text(lean_deg), e.what()}});
  }
  throw std::logic_error("unknown turn query");
}

std::string turn_json(const Design& d, const turns::TurnQuery& q, Workspace& ws, const turns::TurnFields& fields) {
  return tagged(turns::to_json(analyse_turn(d, q, ws, fields)), "turn", d).dump();
}

turns::TurnMap analyse_turn_map(const Design& d, const turns::MapRequest& r, Workspace& ws) {
  const multibody::Whipple m = whipple_of(d);
  try {
    return turns::turn_map(m, linearise(d, ws), r);
  } catch (const turns::NoTurn& e) {
    throw ValidationError({{"bicycle", "the design", std::string("no map of steady turns: ") + e.what()}});
  }
}

std::string turn_map_json(const Design& d, const turns::MapRequest& r, Workspace& ws) {
  auto compute = [&] { return tagged(turns::to_json(analyse_turn_map(d, r, ws)), "turn-map", d).dump(); };
  if (!ws.store) return compute();
  const std::array<double, 4> extra = {r.speed_min, r.speed_max, r.lean_max, r.step};
  return through_store(ws, design_key(kTurnMapKind, d, extra), compute);
}

}  // namespace bikestab

namespace bikestab {

BandWithUncertainty analyse_band_uncertainty(const Design& d, const std::optional<UncertaintyOptions>& options,
                                             Workspace& ws, const std::string& field) {
  BandWithUncertainty r{analyse_band(d, ws), std::nullopt};
  if (!options && !d.bicycle.uncertainty_given) return r;
  const Params* p = d.bicycle.benchmark();
  if (!p)
    throw ValidationError({{field, "sevilla",
                            "the uncertainty of a band is computed from the benchmark parameters: convert the "
                            "bicycle first (bikestab convert --to benchmark)"}});
  if (!d.bicycle.uncertainty)
    throw ValidationError({{field, "no standard deviations",
                            "the bicycle carries no standard deviations: give \"std_dev\" beside its parameters, or "
                            "a BicycleParameters file with +/-"}});
  r.uncertainty = band_uncertainty(*p, r.band.band, *r.band.sensitivities, *d.bicycle.uncertainty,
                                   options.value_or(UncertaintyOptions{}));
  return r;
}

std::string band_json(const Design& d, const std::optional<UncertaintyOptions>& options, Workspace& ws,
                      const std::string& field) {
  const ResultTags tags = tags_of(d);
  const BandWithUncertainty r = analyse_band_uncertainty(d, options, ws, field);
  return result_text(r.band.band, r.band.sensitivities ? &*r.band.sensitivities : nullptr, &tags,
                     r.uncertainty ? &*r.uncertainty : nullptr);
}

}  // namespace bikestab
