// The design parser and the pipeline on what it accepts: JSON text -> parse_json_text ->
// read_bicycle (a BIKE as `--bike FILE` reads it) -> make_design under its own model and, for
// a benchmark bicycle, the multibody one too -> the band (linearise, quartic, modes, exact band,
// sensitivities, serialised) and the eigenvalues at a speed. Oracles: only input errors escape;
// what the pipeline prints is JSON that parses back; and the exact band (Routh-Hurwitz crossings
// of the quartic, core/stability.h) agrees with a second algorithm, the eigenvalues (Eigen's
// solver, core/modes.h), in the middle of every stable interval and of every gap between them
// wider than kMinWidth, unless the eigenvalues there are within kMargin of the imaginary axis
// (relative to their size: the tier "two algorithms" of docs/notation.md).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/input.h"
#include "core/modes.h"
#include "core/pipeline.h"
#include "core/stability.h"
#include "fuzz/fuzz_support.h"

namespace {

using namespace bikestab;

void must_parse(std::string_view what, const std::string& out) {
  if (!nlohmann::json::accept(out)) fuzz::finding(what, "printed text that is not JSON: " + out.substr(0, 200));
}

constexpr double kMinWidth = 1e-3;  // m/s
constexpr double kMargin = 1e-9;

// At speed v the eigenvalues must be stable (or not), as the band says.
void agrees(const Design& d, double v, bool stable, Workspace& ws) {
  if (!(v > 0 && v <= limits::kMaxSpeed)) return;
  const EigenResult e = analyse_eigenvalues(d, v, ws);
  double max_re = -std::numeric_limits<double>::infinity(), size = 0;
  for (const Eigenpair& p : e.modes) {
    max_re = std::max(max_re, p.s.real());
    size = std::max(size, std::abs(p.s));
  }
  if (std::abs(max_re) <= kMargin * std::max(size, 1.0)) return;  // too close to call
  if ((max_re < 0) != stable)
    fuzz::finding("band vs eigenvalues", "at " + std::to_string(v) + " m/s the band says " +
                                             (stable ? "stable" : "unstable") + ", the largest real part is " +
                                             std::to_string(max_re));
}

void analyse(const Design& d) {
  Workspace ws;  // no store: the closed form and the multibody model computed every time
  must_parse("band_json", band_json(d, ws));
  must_parse("eigenvalues_json", eigenvalues_json(d, 5.0, ws));
  const Band band = analyse_band(d, ws).band;
  double from = 0;  // where the current gap began
  for (const StableInterval& i : band.stable_intervals) {
    if (i.lo - from > kMinWidth) agrees(d, (from + i.lo) / 2, false, ws);
    const double hi = i.hi.value_or(limits::kMaxSpeed);
    if (hi - i.lo > kMinWidth) agrees(d, (i.lo + hi) / 2, true, ws);
    from = hi;
  }
  if (limits::kMaxSpeed - from > kMinWidth) agrees(d, (from + limits::kMaxSpeed) / 2, false, ws);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (!fuzz::within_input_limit(size)) return -1;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  fuzz::only_input_errors("design", [&] {
    const nlohmann::json j = parse_json_text(text);
    FieldErrors errors;
    std::optional<Bicycle> bicycle = read_bicycle(j, "", errors);
    errors.throw_if_any();
    if (!bicycle) fuzz::finding("read_bicycle", "nullopt without an error");
    const Design own = make_design(*bicycle, std::nullopt);
    analyse(own);
    if (own.model == Model::closed_form) analyse(make_design(*bicycle, Model::multibody));
  });
  return 0;
}
