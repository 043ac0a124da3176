#include "core/pipeline.h"

#include <bit>
#include <charconv>
#include <stdexcept>

#include "core/design_key.h"
#include "core/json_writer.h"
#include "core/multibody/convert.h"
#include "core/multibody/linearise.h"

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
