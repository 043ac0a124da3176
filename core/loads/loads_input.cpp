#include "core/loads/loads_input.h"

#include <algorithm>
#include <cctype>

#include "core/input.h"
#include "core/rider/combination_uncertainty.h"
#include "core/rider/dataset.h"

namespace bikestab::loads {

using nlohmann::json;

namespace {

std::optional<Eigen::Vector3d> read_vector(const json& v, const std::string& path, bool allow_two,
                                           FieldErrors& errors) {
  if (!v.is_array() || !(v.size() == 3 || (allow_two && v.size() == 2))) {
    errors.add(path, json_text(v), allow_two ? "must be [x, z] or [x, y, z] (m)" : "must be a list of 3 numbers");
    return std::nullopt;
  }
  std::vector<double> x;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (auto n = read_number(v[i], field_index(path, i), errors)) x.push_back(*n);
  if (x.size() != v.size()) return std::nullopt;
  return v.size() == 2 ? Eigen::Vector3d(x[0], 0, x[1]) : Eigen::Vector3d(x[0], x[1], x[2]);
}

std::optional<double> read_positive(const json& j, const std::string& path, std::string_view key, FieldErrors& errors,
                                    bool zero_ok = false) {
  const std::string f = field_path(path, key);
  if (!j.contains(key)) {
    errors.add(f, "missing", "required field");
    return std::nullopt;
  }
  auto x = read_number(j[std::string(key)], f, errors);
  if (x && (zero_ok ? *x < 0 : *x <= 0)) {
    errors.add(f, format_number(*x), zero_ok ? "must be >= 0" : "must be positive");
    return std::nullopt;
  }
  return x;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::optional<Load> read_load(const json& v, const std::string& path, FieldErrors& errors) {
  const std::size_t before = errors.size();
  if (!read_object(v, path, {"body", "shape", "mass", "position"},
                   {"rotation", "sides", "radius", "length", "axis", "name"}, errors))
    return std::nullopt;
  Load l;
  if (v.contains("body")) {
    const json& b = v["body"];
    if (b == "rear")
      l.frame = Frame::rear;
    else if (b == "front")
      l.frame = Frame::front;
    else
      errors.add(field_path(path, "body"), json_text(b),
                 "must be \"rear\" (the rear frame and rider, B) or \"front\" (the fork and handlebar, H)");
  }
  if (v.contains("shape")) {
    const json& s = v["shape"];
    if (s == "point")
      l.shape = Shape::point;
    else if (s == "cuboid")
      l.shape = Shape::cuboid;
    else if (s == "cylinder")
      l.shape = Shape::cylinder;
    else
      errors.add(field_path(path, "shape"), json_text(s), "must be \"point\", \"cuboid\" or \"cylinder\"");
  }
  if (auto m = read_positive(v, path, "mass", errors, true)) l.mass = *m;
  if (v.contains("position"))
    if (auto p = read_vector(v["position"], field_path(path, "position"), true, errors)) l.position = *p;
  if (v.contains("rotation"))
    if (auto r = read_vector(v["rotation"], field_path(path, "rotation"), false, errors)) l.rotation = *r;
  if (v.contains("name")) read_string(v["name"], field_path(path, "name"), 200, errors);
  auto refuse = [&](std::string_view key, std::string_view shape) {
    if (v.contains(key))
      errors.add(field_path(path, key), json_text(v[std::string(key)]),
                 "not a field of a " + std::string(shape) + " load");
  };
  if (errors.size() == before) {
    if (l.shape == Shape::cuboid) {
      if (!v.contains("sides")) {
        errors.add(field_path(path, "sides"), "missing", "required for a cuboid: [a, b, c] (m) along its x, y, z");
      } else if (auto s = read_vector(v["sides"], field_path(path, "sides"), false, errors)) {
        if ((s->array() <= 0).any())
          errors.add(field_path(path, "sides"), json_text(v["sides"]), "must be positive lengths (m)");
        l.sides = *s;
      }
      for (auto k : {"radius", "length", "axis"}) refuse(k, "cuboid");
    } else if (l.shape == Shape::cylinder) {
      if (auto r = read_positive(v, path, "radius", errors)) l.radius = *r;
      if (auto len = read_positive(v, path, "length", errors, true)) l.length = *len;
      if (v.contains("axis")) {
        const json& a = v["axis"];
        if (a == "x")
          l.axis = 0;
        else if (a == "y")
          l.axis = 1;
        else if (a == "z")
          l.axis = 2;
        else
          errors.add(field_path(path, "axis"), json_text(a), "must be \"x\", \"y\" or \"z\" (the load's own axes)");
      }
      refuse("sides", "cylinder");
    } else {
      for (auto k : {"sides", "radius", "length", "axis"}) refuse(k, "point");
    }
  }
  if (errors.size() != before) return std::nullopt;
  return l;
}

std::optional<std::vector<Load>> read_loads(const json& v, const std::string& path, FieldErrors& errors) {
  if (!v.is_array() || v.size() > kMaxLoads) {
    errors.add(path, json_text(v), "must be a list of at most " + std::to_string(kMaxLoads) + " loads");
    return std::nullopt;
  }
  const std::size_t before = errors.size();
  std::vector<Load> out;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (auto l = read_load(v[i], field_index(path, i), errors)) out.push_back(*l);
  if (errors.size() != before) return std::nullopt;
  return out;
}

json load_to_json(const Load& l) {
  json j = {{"body", frame_name(l.frame)},
            {"shape", shape_name(l.shape)},
            {"mass", l.mass},
            {"position", {l.position.x(), l.position.y(), l.position.z()}}};
  if (!l.rotation.isZero()) j["rotation"] = {l.rotation.x(), l.rotation.y(), l.rotation.z()};
  if (l.shape == Shape::cuboid) j["sides"] = {l.sides.x(), l.sides.y(), l.sides.z()};
  if (l.shape == Shape::cylinder) {
    j["radius"] = l.radius;
    j["length"] = l.length;
    j["axis"] = std::string(1, "xyz"[l.axis]);
  }
  return j;
}

namespace {

std::optional<Params> read_rider(const json& r, const std::string& path, const Bicycle& b, const Params& p,
                                 FieldErrors& errors) {
  const std::size_t before = errors.size();
  if (!read_object(r, path, {}, {"preset", "yeadon_meas", "yeadon_cfg", "measured", "geometry", "variant"}, errors))
    return std::nullopt;
  if (r.contains("preset") == r.contains("yeadon_meas")) {
    errors.add(path, json_text(r), "must hold \"preset\" (a rider of the data set) or \"yeadon_meas\" (the text of a "
                                   "YeadonMeas.txt), not both");
    return std::nullopt;
  }
  rider::YeadonVariant variant = rider::YeadonVariant::package;
  if (r.contains("variant")) {
    if (r["variant"] == "corrected")
      variant = rider::YeadonVariant::corrected;
    else if (r["variant"] != "package")
      errors.add(field_path(path, "variant"), json_text(r["variant"]), "must be \"package\" or \"corrected\"");
  }
  // The bicycle's seat and handlebar.
  std::optional<rider::SeatGeometry> geometry;
  std::string where = path;
  const auto from_dataset = rider::dataset_bicycle(b.name);
  if (b.name.find('+') != std::string::npos) {
    errors.add(path, json_text(r), "the bicycle " + json_text(b.name) + " has a rider already");
    return std::nullopt;
  }
  try {
    if (r.contains("measured")) {
      const std::string f = field_path(path, "measured");
      if (auto text = read_string(r["measured"], f, limits::kMaxInputBytes, errors)) {
        FieldErrors g;
        auto m = files::parse_text_file(*text, f);
        geometry = rider::read_seat_geometry(m, g);
        where = m.field("LhbF");
        g.throw_if_any();
      }
    } else if (r.contains("geometry")) {
      const std::string f = field_path(path, "geometry");
      const json& g = r["geometry"];
      if (read_object(g, f, {"lcs", "hbb", "lsp", "lst", "lamst", "whb", "LhbR", "LhbF"}, {}, errors)) {
        rider::SeatGeometry s;
        double* out[] = {&s.lcs, &s.hbb, &s.lsp, &s.lst, &s.lamst, &s.whb, &s.LhbR, &s.LhbF};
        const char* names[] = {"lcs", "hbb", "lsp", "lst", "lamst", "whb", "LhbR", "LhbF"};
        for (int i = 0; i < 8; ++i)
          if (g.contains(names[i]))
            if (auto x = read_positive(g, f, names[i], errors)) *out[i] = *x;
        geometry = s;
      }
    } else if (from_dataset) {
      geometry = from_dataset->geometry;
      where = from_dataset->handlebar_field;
    } else {
      errors.add(path, json_text(r),
                 "the bicycle has no measured seat and handlebar: give \"measured\" (its Measured.txt text) or "
                 "\"geometry\" ({lcs, hbb, lsp, lst, lamst, whb, LhbR, LhbF}) in the rider, or a bicycle of the "
                 "BicycleParameters data set");
    }
    // The rider.
    std::optional<rider::Measurements> meas;
    std::optional<rider::Configuration> cfg;
    std::vector<std::pair<std::string, std::string>> cfg_files;
    if (r.contains("preset")) {
      const std::string f = field_path(path, "preset");
      if (auto name = read_string(r["preset"], f, 100, errors)) {
        auto rd = rider::dataset_rider(*name);
        if (!rd) {
          std::string list;
          for (const auto& n : rider::dataset_riders()) list += (list.empty() ? "" : ", ") + lower(n);
          errors.add(f, json_text(*name), "unknown rider (the data set's riders: " + list + ")");
        } else {
          meas = rd->measurements;
          cfg_files = rd->cfg_files;
        }
      }
    } else if (auto text = read_string(r["yeadon_meas"], field_path(path, "yeadon_meas"), limits::kMaxInputBytes,
                                       errors)) {
      meas = rider::read_measurements(*text, field_path(path, "yeadon_meas"));
    }
    if (r.contains("yeadon_cfg")) {
      if (auto text = read_string(r["yeadon_cfg"], field_path(path, "yeadon_cfg"), limits::kMaxInputBytes, errors))
        cfg = rider::read_configuration(*text, field_path(path, "yeadon_cfg"));
    } else if (!cfg_files.empty()) {
      std::string chosen = cfg_files.front().second;
      for (const auto& [bike, file] : cfg_files)
        if (lower(bike) == lower(b.name) || (from_dataset && bike == from_dataset->name)) chosen = file;
      cfg = rider::read_configuration(*rider::dataset_text(chosen), chosen);
    } else {
      cfg = rider::Configuration{};
    }
    if (errors.size() != before || !geometry || !meas || !cfg) return std::nullopt;
    return rider::rider_on_bicycle(p, *geometry, *meas, *cfg, where, variant);
  } catch (const ValidationError& e) {
    errors.add(e);
    return std::nullopt;
  }
}

}  // namespace

std::optional<Bicycle> read_bicycle_additions(const json& j, const std::string& path, Bicycle b, FieldErrors& errors) {
  const std::size_t before = errors.size();
  const Params* p = b.benchmark();
  if (!p) {
    errors.add(field_path(path, j.contains("rider") ? "rider" : "loads"), "sevilla",
               "riders and loads are added to a bicycle in the benchmark parametrisation");
    return std::nullopt;
  }
  Params out = *p;
  if (j.contains("rider")) {
    auto q = read_rider(j["rider"], field_path(path, "rider"), b, out, errors);
    if (!q) return std::nullopt;
    out = *q;
  }
  if (j.contains("loads")) {
    const std::string f = field_path(path, "loads");
    auto list = read_loads(j["loads"], f, errors);
    if (!list) return std::nullopt;
    try {
      out = add_loads(out, *list, f);
    } catch (const ValidationError& e) {
      errors.add(e);
      return std::nullopt;
    }
  }
  for (const auto& e : check(out))
    errors.add(field_path(path, j.contains("loads") ? "loads" : "rider"), e.value,
               "makes the bicycle unrealisable: " + e.field + ": " + e.message);
  if (errors.size() != before) return std::nullopt;
  // the bicycle's uncertainty through the combination, the rider and loads exact
  if (b.uncertainty) b.uncertainty = rider::combined_uncertainty(*p, out, *b.uncertainty);
  b.params = out;
  return b;
}

}  // namespace bikestab::loads
