// The study-spec parser (studies/spec.h), as `POST /api/v1/studies` and `bikestab study run`
// read a spec: JSON text -> parse_json_text -> parse_study_spec. Oracles: only input errors
// escape; the canonical form of an accepted spec parses again, to the same canonical form
// (the header's promise: parse_study_spec(spec_to_json(s)) gives s back), and its evaluation
// count stays within the limits.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

#include "core/input.h"
#include "fuzz/fuzz_support.h"
#include "studies/spec.h"

using namespace bikestab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (!fuzz::within_input_limit(size)) return -1;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::optional<studies::StudySpec> spec;
  fuzz::only_input_errors("parse_study_spec", [&] { spec = studies::parse_study_spec(parse_json_text(text)); });
  if (!spec) return 0;
  const nlohmann::json canonical = studies::spec_to_json(*spec);
  try {
    const nlohmann::json again = studies::spec_to_json(studies::parse_study_spec(canonical));
    if (again != canonical)
      fuzz::finding("spec_to_json", "canonical form changed: " + json_text(canonical) + " -> " + json_text(again));
  } catch (const std::exception& e) {
    fuzz::finding("parse_study_spec(spec_to_json(s))", json_text(canonical) + ": " + e.what());
  }
  const int n = spec->total_evaluations();
  const bool within = spec->kind == studies::Kind::sweep
                          ? n >= 1 && static_cast<std::size_t>(n) <= limits::kMaxGridPoints
                          : n >= 1 && n <= limits::kMaxEvaluations;
  if (!within) fuzz::finding("total_evaluations", std::to_string(n) + " for " + json_text(canonical));
  return 0;
}
