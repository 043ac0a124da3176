#include "core/rider/dataset.h"

#include "core/files/bp_bicycle.h"
#include "core/rider/combination_uncertainty.h"

#include <algorithm>
#include <cctype>
#include <initializer_list>

#include "core/bp_dataset_data.h"

namespace bikestab::rider {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string join(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (auto p : parts) out.append(p);
  return out;
}

bool starts_with(std::string_view s, std::string_view p) { return s.substr(0, p.size()) == p; }
bool ends_with(std::string_view s, std::string_view p) {
  return s.size() >= p.size() && s.substr(s.size() - p.size()) == p;
}

// The folder names below `prefix` ("riders/" -> Jason, Luke, ...).
std::vector<std::string> folders(std::string_view prefix) {
  std::vector<std::string> out;
  for (const auto& [path, text] : kBpDataFiles) {
    const std::string_view p(path);
    if (!starts_with(p, prefix)) continue;
    const std::string_view rest = p.substr(prefix.size());
    const std::string name(rest.substr(0, rest.find('/')));
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<std::string> folder(std::string_view prefix, std::string_view name) {
  for (const auto& f : folders(prefix))
    if (lower(f) == lower(name)) return f;
  return std::nullopt;
}

}  // namespace

std::optional<std::string_view> dataset_text(std::string_view path) {
  for (const auto& [p, text] : kBpDataFiles)
    if (path == p) return std::string_view(text);
  return std::nullopt;
}

std::vector<std::string> dataset_riders() {
  std::vector<std::string> out;
  for (const auto& r : folders("riders/"))
    if (dataset_text(join({"riders/", r, "/RawData/", r, "YeadonMeas.txt"}))) out.push_back(r);
  return out;
}

std::optional<DatasetRider> dataset_rider(std::string_view name) {
  const auto r = folder("riders/", name);
  if (!r) return std::nullopt;
  DatasetRider out;
  out.name = *r;
  const std::string dir = join({"riders/", *r, "/RawData/"});
  out.meas_file = dir + *r + "YeadonMeas.txt";
  const auto text = dataset_text(out.meas_file);
  if (!text) return std::nullopt;
  out.measurements = read_measurements(*text, out.meas_file);
  for (const auto& [path, t] : kBpDataFiles) {
    const std::string_view p(path);
    if (!starts_with(p, dir + *r) || !ends_with(p, "YeadonCFG.txt")) continue;
    const std::string_view file = p.substr(dir.size());
    const std::string bike(file.substr(r->size(), file.size() - r->size() - std::string_view("YeadonCFG.txt").size()));
    if (!bike.empty()) out.cfg_files.emplace_back(bike, std::string(p));
  }
  std::sort(out.cfg_files.begin(), out.cfg_files.end());
  return out;
}

std::optional<DatasetBicycle> dataset_bicycle(std::string_view name) {
  const auto b = folder("bicycles/", name);
  if (!b) return std::nullopt;
  DatasetBicycle out;
  out.name = *b;
  out.measured_file = join({"bicycles/", *b, "/RawData/", *b, "Measured.txt"});
  const auto measured = dataset_text(out.measured_file);
  if (!measured) return std::nullopt;
  const auto m = files::parse_text_file(*measured, out.measured_file);
  FieldErrors errors;
  out.geometry = read_seat_geometry(m, errors);
  out.handlebar_field = m.field("LhbF");
  errors.throw_if_any();
  // As BicycleParameters does: its Benchmark.txt when it has one, else computed from Measured.txt;
  // the file's values as they are (not `realised`: the pitch inertias do not enter the rider's
  // placement, and add_rider sums the file's numbers).
  const std::string bench_file = join({"bicycles/", *b, "/Parameters/", *b, "Benchmark.txt"});
  const files::UncertainParams u = [&] {
    if (const auto bench = dataset_text(bench_file)) return files::read_benchmark_txt(*bench, bench_file);
    return files::read_measured_txt(*measured, out.measured_file);
  }();
  out.benchmark = u.value;
  out.uncertainty = ParamUncertainty{u.std, u.covariance};
  return out;
}

std::vector<RiderCombination> dataset_combinations() {
  std::vector<RiderCombination> out;
  for (const auto& r : dataset_riders()) {
    const auto rider = dataset_rider(r);
    if (!rider) continue;
    for (const auto& [bike, cfg] : rider->cfg_files) {
      const auto b = folder("bicycles/", bike);
      if (!b || !dataset_text(join({"bicycles/", *b, "/RawData/", *b, "Measured.txt"}))) continue;
      out.push_back({*b, r, lower(*b) + "+" + lower(r)});
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.preset < y.preset; });
  return out;
}

Params rider_on_bicycle(const Params& bicycle, const SeatGeometry& geometry, const Measurements& m,
                        const Configuration& cfg, const std::string& where, YeadonVariant variant) {
  const Human human(m, DensitySet::dempster, true, variant);
  return add_rider(bicycle, place_rider(human, cfg, geometry, bicycle, where));
}

std::vector<Bicycle> rider_presets() {
  std::vector<Bicycle> out;
  for (const auto& c : dataset_combinations()) {
    const auto bike = dataset_bicycle(c.bicycle);
    const auto rider = dataset_rider(c.rider);
    const std::optional<Params> params = bike->benchmark;
    std::string cfg_path;
    for (const auto& [b, path] : rider->cfg_files)
      if (lower(b) == lower(c.bicycle)) cfg_path = path;
    const Configuration cfg = read_configuration(*dataset_text(cfg_path), cfg_path);
    Bicycle b;
    b.name = c.preset;
    try {
      const Params combined = rider_on_bicycle(*params, bike->geometry, rider->measurements, cfg, bike->handlebar_field);
      b.params = combined;
      b.uncertainty = combined_uncertainty(*params, combined, bike->uncertainty);
    } catch (const ValidationError&) {
      continue;  // the rider cannot reach this bicycle's handlebars (stratos+jason, docs/RIDERS.md)
    }
    out.push_back(std::move(b));
  }
  return out;
}

}  // namespace bikestab::rider
