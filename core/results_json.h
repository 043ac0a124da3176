// JSON forms of the engine's results, shared by the CLI, the HTTP API and the studies so that
// all print the same numbers to the last digit (the shortest digits that read back to the same
// double). result_text() writes the text directly (json_writer.h), keys sorted; to_json() is
// the same text parsed, for callers that edit or embed it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/stability.h"
#include "core/sweep.h"

namespace bikestab {

// What a result was computed with, written as its "model" and "parametrisation" keys, beside
// its "convention" (always the benchmark's, whatever the parametrisation of the input).
struct ResultTags {
  std::string_view model;
  std::string_view parametrisation;
};

std::string result_text(const Canonical& m, const ResultTags* tags = nullptr);
std::string result_text(const EigenResult& r, const ResultTags* tags = nullptr);
std::string result_text(const Sweep& s, const ResultTags* tags = nullptr);
struct BandUncertainty;  // core/band_uncertainty.h
// The band, and the sensitivities and the uncertainty when given.
std::string result_text(const Band& b, const Sensitivities* s, const ResultTags* tags = nullptr,
                        const BandUncertainty* u = nullptr);

nlohmann::json to_json(const Canonical& m);
nlohmann::json to_json(const EigenResult& r);
nlohmann::json to_json(const Sweep& s);
nlohmann::json to_json(const Band& b, const Sensitivities* s = nullptr);

// "self-stable from 4.2924 to 6.0243 m/s", "self-stable above 2.1 m/s", "never self-stable".
std::string describe(const Band& b);

}  // namespace bikestab
