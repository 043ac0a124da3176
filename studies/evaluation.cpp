#include "studies/evaluation.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string_view>

#include "core/roots.h"

namespace bikestab::studies {

namespace {

using nlohmann::json;

// Shortest text that reads back as the same double (std::to_chars without a precision).
void append_number(std::string& out, double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

void append_optional(std::string& out, const std::optional<double>& x) {
  if (x) {
    append_number(out, *x);
  } else {
    out += "null";
  }
}

std::optional<double> optional_number(const json& j, const char* key) {
  const json& v = j.at(key);
  if (v.is_null()) return std::nullopt;
  return v.get<double>();
}

// Maps [0, inf) onto [0, 1), monotone: surrogates and violations stay below the next tier.
double squash(double x) {
  return x / (1 + x);
}

bool stable_at_top(const std::vector<StableInterval>& intervals, const SpeedRange& range) {
  return std::any_of(intervals.begin(), intervals.end(),
                     [&](const StableInterval& iv) { return iv.lo < range.to && (!iv.hi || *iv.hi >= range.to); });
}

}  // namespace

double stable_length(const std::vector<StableInterval>& intervals, const SpeedRange& range) {
  double total = 0;
  for (const auto& iv : intervals) {
    const double lo = std::max(iv.lo, range.from);
    const double hi = std::min(iv.hi.value_or(std::numeric_limits<double>::infinity()), range.to);
    if (hi > lo) total += hi - lo;
  }
  return total;
}

double least_unstable_margin(const Canonical& m, const SpeedRange& range) {
  const CharPoly cp = char_poly(m);
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < kMarginSpeeds; ++k) {
    const double v = range.from + (range.to - range.from) * k / (kMarginSpeeds - 1);
    const QuarticRoots r = quartic_roots(cp.at(v));
    double abscissa = -std::numeric_limits<double>::infinity();
    for (const auto& s : r.s) abscissa = std::max(abscissa, s.real());
    best = std::min(best, abscissa);
  }
  return best;
}

Evaluation evaluate_design(const Params& p, Model model, const SpeedRange& range) {
  Evaluation e;
  e.errors = check(p);
  if (!e.errors.empty()) return e;
  return evaluate_checked_design(p, model, range);
}

Evaluation evaluate_checked_design(const Params& p, Model model, const SpeedRange& range) {
  Evaluation e;
  Bike bike;
  bike.params = p;
  Canonical m;
  try {
    m = linearise(bike, model);
  } catch (const ValidationError& ex) {
    e.errors = ex.errors();
    return e;
  }
  const Band band = stability_band(m);
  e.realisable = true;
  e.stable_intervals = band.stable_intervals;
  e.weave_speed = band.weave_speed;
  e.capsize_speed = band.capsize_speed;
  if (stable_length(e.stable_intervals, range) == 0 || !e.weave_speed) e.margin = least_unstable_margin(m, range);
  return e;
}

std::string evaluation_to_text(const Evaluation& e) {
  if (!e.realisable) return evaluation_to_json(e).dump();
  std::string out;
  out.reserve(160);
  out += R"({"realisable":true,"stable_intervals":[)";
  for (std::size_t i = 0; i < e.stable_intervals.size(); ++i) {
    if (i > 0) out += ',';
    out += '[';
    append_number(out, e.stable_intervals[i].lo);
    out += ',';
    append_optional(out, e.stable_intervals[i].hi);
    out += ']';
  }
  out += R"(],"weave_speed":)";
  append_optional(out, e.weave_speed);
  out += R"(,"capsize_speed":)";
  append_optional(out, e.capsize_speed);
  out += R"(,"margin":)";
  append_optional(out, e.margin);
  out += '}';
  return out;
}

nlohmann::json evaluation_to_json(const Evaluation& e) {
  if (!e.realisable) {
    json errors = json::array();
    for (const auto& err : e.errors)
      errors.push_back({{"field", err.field}, {"value", err.value}, {"message", err.message}});
    return {{"realisable", false}, {"errors", errors}};
  }
  json intervals = json::array();
  for (const auto& iv : e.stable_intervals) intervals.push_back({iv.lo, iv.hi ? json(*iv.hi) : json(nullptr)});
  auto opt = [](const std::optional<double>& x) { return x ? json(*x) : json(nullptr); };
  return {{"realisable", true},
          {"stable_intervals", intervals},
          {"weave_speed", opt(e.weave_speed)},
          {"capsize_speed", opt(e.capsize_speed)},
          {"margin", opt(e.margin)}};
}

namespace {

// The exact form evaluation_to_text() writes for a realisable design, read without a JSON
// parser (the hot path of a repeated study); false on anything else.
class FastReader {
 public:
  explicit FastReader(const std::string& t) : p_(t.data()), end_(t.data() + t.size()) {}
  bool literal(std::string_view s) {
    if (static_cast<std::size_t>(end_ - p_) < s.size() || std::string_view(p_, s.size()) != s) return false;
    p_ += s.size();
    return true;
  }
  bool number(std::optional<double>& x) {
    if (literal("null")) {
      x.reset();
      return true;
    }
    double v = 0;
    const auto r = std::from_chars(p_, end_, v);
    if (r.ec != std::errc()) return false;
    p_ = r.ptr;
    x = v;
    return true;
  }
  bool done() const { return p_ == end_; }

 private:
  const char* p_;
  const char* end_;
};

bool read_fast(const std::string& text, Evaluation& e) {
  FastReader r(text);
  if (!r.literal(R"({"realisable":true,"stable_intervals":[)")) return false;
  e.realisable = true;
  if (!r.literal("]")) {
    do {
      std::optional<double> lo, hi;
      if (!r.literal("[") || !r.number(lo) || !lo || !r.literal(",") || !r.number(hi) || !r.literal("]")) return false;
      e.stable_intervals.push_back({*lo, hi});
    } while (r.literal(","));
    if (!r.literal("]")) return false;
  }
  return r.literal(R"(,"weave_speed":)") && r.number(e.weave_speed) && r.literal(R"(,"capsize_speed":)") &&
         r.number(e.capsize_speed) && r.literal(R"(,"margin":)") && r.number(e.margin) && r.literal("}") && r.done();
}

}  // namespace

Evaluation evaluation_from_text(const std::string& text) {
  Evaluation e;
  if (read_fast(text, e)) return e;
  e = Evaluation{};
  try {
    const json j = json::parse(text);
    e.realisable = j.at("realisable").get<bool>();
    if (!e.realisable) {
      for (const auto& err : j.at("errors"))
        e.errors.push_back({err.at("field").get<std::string>(), err.at("value").get<std::string>(),
                            err.at("message").get<std::string>()});
      return e;
    }
    for (const auto& iv : j.at("stable_intervals")) {
      StableInterval s{iv.at(0).get<double>(), std::nullopt};
      if (!iv.at(1).is_null()) s.hi = iv.at(1).get<double>();
      e.stable_intervals.push_back(s);
    }
    e.weave_speed = optional_number(j, "weave_speed");
    e.capsize_speed = optional_number(j, "capsize_speed");
    e.margin = optional_number(j, "margin");
  } catch (const json::exception& ex) {
    throw std::runtime_error(std::string("malformed cached study evaluation: ") + ex.what());
  }
  return e;
}

Score score(const Evaluation& e, const OptimiseSpec& spec, const SpeedRange& range) {
  Score s;
  if (!e.realisable) {
    s.merit = kUnrealisableMerit;
    return s;
  }
  s.realisable = true;
  const double length = stable_length(e.stable_intervals, range);
  const double margin = squash(std::max(e.margin.value_or(0.0), 0.0));
  switch (spec.objective) {
    case Objective::stable_range:
      s.objective = length;
      s.merit = length > 0 ? -length : margin;
      break;
    case Objective::weave_speed:
      s.objective = e.weave_speed;
      s.merit = e.weave_speed ? std::min(*e.weave_speed, kMaxSpeed) : kMaxSpeed + margin;
      break;
    case Objective::capsize_speed:
      if (e.capsize_speed) {
        s.objective = std::min(*e.capsize_speed, range.to);
      } else if (stable_at_top(e.stable_intervals, range)) {
        s.objective = range.to;  // capsize never becomes unstable below the top of the range
      }
      s.merit = s.objective ? -*s.objective : margin;
      break;
  }
  for (const auto& c : spec.constraints) {
    double q = 0;
    switch (c.quantity) {
      case Quantity::weave_speed:
        q = e.weave_speed.value_or(kMaxSpeed);
        break;
      case Quantity::capsize_speed:
        q = e.capsize_speed.value_or(kMaxSpeed);
        break;
      case Quantity::stable_range:
        q = length;
        break;
    }
    if (c.min && q < *c.min) s.violation += *c.min - q;
    if (c.max && q > *c.max) s.violation += q - *c.max;
  }
  s.feasible = s.violation == 0;
  s.merit += kPenalty * s.violation;
  return s;
}

bool better(const Score& a, const Score& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (a.feasible) return a.merit < b.merit;
  if (a.realisable != b.realisable) return a.realisable;
  if (a.violation != b.violation) return a.violation < b.violation;
  return a.merit < b.merit;
}

}  // namespace bikestab::studies
