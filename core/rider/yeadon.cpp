#include "core/rider/yeadon.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <unordered_map>
#include <vector>

namespace bikestab::rider {

namespace {

constexpr double kPi = std::numbers::pi;

// ---- the `name: value` files ----

struct ColonEntry {
  std::string name;
  double value = 0;
  int line = 0;
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool identifier(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) return false;
  return true;
}

std::string at(const std::string& file, int line, std::string_view name = {}) {
  std::string f = file + ":" + std::to_string(line);
  if (!name.empty()) f.append(": ").append(name);
  return f;
}

// Every `name: value` line; comments (`#` to the end of the line) and blank lines skipped.
std::vector<ColonEntry> read_colon_file(std::string_view text, const std::string& file, FieldErrors& errors) {
  std::vector<ColonEntry> out;
  int line = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view raw = text.substr(pos, end - pos);
    pos = end + 1;
    ++line;
    if (const auto hash = raw.find('#'); hash != std::string_view::npos) raw = raw.substr(0, hash);
    raw = trim(raw);
    if (raw.empty()) {
      if (end == text.size()) break;
      continue;
    }
    const auto colon = raw.find(':');
    if (colon == std::string_view::npos) {
      errors.add(at(file, line), std::string(raw), "malformed line: expected `name: value`");
      continue;
    }
    const std::string_view name = trim(raw.substr(0, colon)), value = trim(raw.substr(colon + 1));
    if (!identifier(name)) {
      errors.add(at(file, line), std::string(raw), "malformed line: the name before `:` must be an identifier");
      continue;
    }
    const std::string v(value);
    char* stop = nullptr;
    const double x = v.empty() ? 0 : std::strtod(v.c_str(), &stop);
    if (v.empty() || stop != v.c_str() + v.size() || !std::isfinite(x)) {
      errors.add(at(file, line, name), v.empty() ? "missing" : v, "must be a finite number");
      continue;
    }
    bool twice = false;
    for (const auto& e : out) twice = twice || e.name == name;
    if (twice) {
      errors.add(at(file, line, name), v, "given twice; each name may appear once");
      continue;
    }
    out.push_back({std::string(name), x, line});
    if (end == text.size()) break;
  }
  return out;
}

// The yeadon package's older names of configuration angles.
std::string_view current_name(std::string_view name) {
  static constexpr std::pair<std::string_view, std::string_view> kOld[] = {
      {"somersalt", "somersault"},       {"CA1elevation", "CA1extension"},
      {"CB1elevation", "CB1extension"},  {"CA1abduction", "CA1adduction"},
      {"A1A2flexion", "A1A2extension"},  {"B1B2flexion", "B1B2extension"},
      {"TClateralSpinalFlexion", "TCsagittalSpinalFlexion"},
      {"PJ1flexion", "PJ1extension"},    {"PK1flexion", "PK1extension"},
      {"PJ1abduction", "PJ1adduction"},  {"PTfrontalFlexion", "PTbending"}};
  for (const auto& [old, now] : kOld)
    if (name == old) return now;
  return name;
}

// ---- geometry ----

// A stadium: radius r of its semicircular ends, half-length t of its straight sides.
struct Stadium {
  double r = 0, t = 0, width = 0;
  bool ap = false;  // long axis antero-posterior (the heels) instead of medio-lateral
};

Stadium circle(double r) { return {r, 0, 2 * r}; }
Stadium from_perimeter(double p) { return circle(p / (2 * kPi)); }
// Perimeter p = 4t + 2 pi r, width w = 2t + 2r. A pair with 2 < p/w < pi has no stadium
// (r or t negative): the package then takes the circle of the same perimeter.
Stadium from_perimeter_width(double p, double w, bool ap = false) {
  Stadium s{(p - 2 * w) / (2 * kPi - 4), (kPi * w - p) / (2 * kPi - 4), w, ap};
  if (s.r < 0 || s.t < 0) {
    s = from_perimeter(p);
    s.ap = ap;
  }
  return s;
}
// Depth d = 2r and width w: p = 2w + (pi - 2) d; a pair with no stadium becomes the circle of
// diameter w.
Stadium from_depth_width(double d, double w) {
  const double p = 2 * w + (kPi - 2) * d;
  Stadium s{(p - 2 * w) / (2 * kPi - 4), (kPi * w - p) / (2 * kPi - 4), w};
  if (s.r < 0 || s.t < 0) s = circle(0.5 * w);
  return s;
}

double F1(double a, double b) { return 1 + (a + b) / 2 + a * b / 3; }
double F2(double a, double b) { return 0.5 + (a + b) / 3 + a * b / 4; }
double F3(double a, double b) { return 1.0 / 3 + (a + b) / 4 + a * b / 5; }
double F4(double a, double b) {
  return 1 + (a + 3 * b) / 2 + (a * b + b * b) + (3 * a * b * b + b * b * b) / 4 + a * b * b * b / 5;
}
double F5(double a, double b) {
  return 1 + (a + b) + (a * a + 4 * a * b + b * b) / 3 + a * b * (a + b) / 2 + a * a * b * b / 5;
}

// Yeadon (1990), Appendix: the solid between stadium s0 (at z = 0) and s1 (at z = h), the
// stadium at height z having r = r0 (1 + a z/h), t = t0 (1 + b z/h). The formulas divide by t0,
// so a solid whose base is a circle is integrated from its other end.
Human::Solid stadium_solid(double D, const Stadium& s0, const Stadium& s1, double h, YeadonVariant variant) {
  const bool swap = s0.t == 0;
  const Stadium& lo = swap ? s1 : s0;
  const Stadium& hi = swap ? s0 : s1;
  const double r0 = lo.r, t0 = lo.t;
  const double a = (hi.r - r0) / r0;
  const double b = t0 == 0 ? 1.0 : (hi.t - t0) / t0;  // t0 = 0: a truncated cone, t = 0 throughout
  Human::Solid out;
  out.height = h;
  out.mass = D * h * r0 * (4 * t0 * F1(a, b) + kPi * r0 * F1(a, a));
  const double z = D * h * h * (4 * r0 * t0 * F2(a, b) + kPi * r0 * r0 * F2(a, a)) / out.mass;  // from lo
  // Measured from s0: h - z when integrated from s1. The package does so only when the solid is
  // not a cone (t0 != 0 after the swap).
  const bool from_top = swap && (variant == YeadonVariant::corrected || t0 != 0);
  out.zcom = from_top ? h - z : z;
  const double Iz = D * h *
                    (4 * r0 * t0 * t0 * t0 * F4(a, b) / 3 + kPi * r0 * r0 * t0 * t0 * F5(a, b) +
                     4 * r0 * r0 * r0 * t0 * F4(b, a) + kPi * r0 * r0 * r0 * r0 * F4(a, a) / 2);
  const double axial = D * h * h * h * (4 * r0 * t0 * F3(a, b) + kPi * r0 * r0 * F3(a, a));
  const double Iy = D * h *
                        (4 * r0 * t0 * t0 * t0 * F4(a, b) / 3 + kPi * r0 * r0 * t0 * t0 * F5(a, b) +
                         8 * r0 * r0 * r0 * t0 * F4(b, a) / 3 + kPi * r0 * r0 * r0 * r0 * F4(a, a) / 4) +
                    axial;
  const double Ix = D * h * (4 * r0 * t0 * t0 * t0 * F4(a, b) / 3 + kPi * r0 * r0 * r0 * r0 * F4(a, a) / 4) + axial;
  out.moments = {Ix - out.mass * z * z, Iy - out.mass * z * z, Iz};
  if (s0.ap || s1.ap) std::swap(out.moments.x(), out.moments.y());  // the long axis along y
  return out;
}

// Semi-ellipsoid of circular base radius r (at z = 0) and height h.
Human::Solid semi_ellipsoid(double D, double perimeter, double h) {
  const double r = perimeter / (2 * kPi);
  Human::Solid out;
  out.height = h;
  out.mass = D * 2.0 / 3 * kPi * r * r * h;
  out.zcom = 3.0 / 8 * h;
  const double Ixy = D * kPi * (2.0 / 15 * r * r * h * (r * r + h * h) - 3.0 / 32 * r * r * h * h * h);
  out.moments = {Ixy, Ixy, D * 4.0 / 15 * kPi * r * r * r * r * h};
  return out;
}

// Body-fixed 1-2-3 rotation: Rx(a) Ry(b) Rz(c).
Eigen::Matrix3d euler123(double a, double b, double c) {
  return (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(b, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(c, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

enum Seg { kHeadNeck, kShoulders, kThorax, kAbdomenPelvis, kUpperArm, kForearm, kHand, kThigh, kLowerLeg, kFoot };
// Segment densities [kg/m^3] (the yeadon package's tables).
constexpr double kDensity[3][10] = {
    {1110, 1040, 920, 1010, 1070, 1130, 1160, 1050, 1090, 1100},   // Dempster
    {1056, 853, 853, 853, 1005, 1052, 1080, 1020, 1078, 1091},     // Chandler
    {1070, 1019, 1019, 1019, 1056, 1089, 1109, 1044, 1085, 1084}};  // Clauser

// Solid index ranges: s0-s7 (0-7), a0-a6 (8-14), b0-b6 (15-21), j0-j8 (22-30), k0-k8 (31-39).
constexpr int kA = 8, kB = 15, kJ = 22, kK = 31;

}  // namespace

const std::array<AngleRange, 21> kConfigurationRanges = {{{-kPi, kPi},
                                                          {-kPi, kPi},
                                                          {-kPi, kPi},
                                                          {-kPi / 2, kPi},
                                                          {-kPi / 2, kPi / 2},
                                                          {-kPi / 2, kPi / 2},
                                                          {-kPi / 2, kPi / 2},
                                                          {-kPi, kPi / 2},
                                                          {-3 * kPi / 2, kPi / 2},
                                                          {-kPi, kPi},
                                                          {-kPi, kPi / 2},
                                                          {-kPi / 2, 3 * kPi / 2},
                                                          {-kPi, kPi},
                                                          {-kPi, 0},
                                                          {-kPi, 0},
                                                          {-kPi, kPi / 2},
                                                          {-kPi / 2, kPi / 2},
                                                          {-kPi, kPi / 2},
                                                          {-kPi / 2, kPi / 2},
                                                          {0, kPi},
                                                          {0, kPi}}};

std::optional<std::size_t> measurement_index(std::string_view name) {
  static const std::unordered_map<std::string_view, std::size_t> index = [] {
    std::unordered_map<std::string_view, std::size_t> m;
    for (std::size_t i = 0; i < kMeasurementNames.size(); ++i) m.emplace(kMeasurementNames[i], i);
    return m;
  }();
  const auto it = index.find(name);
  if (it == index.end()) return std::nullopt;
  return it->second;
}

std::optional<std::size_t> configuration_index(std::string_view name) {
  for (std::size_t i = 0; i < kConfigurationNames.size(); ++i)
    if (kConfigurationNames[i] == name) return i;
  return std::nullopt;
}

double Measurements::operator()(std::string_view name) const {
  const auto i = measurement_index(name);
  if (!i) throw std::out_of_range("no Yeadon measurement " + std::string(name));
  return values[*i];
}

double& Configuration::operator[](std::string_view name) {
  const auto i = configuration_index(name);
  if (!i) throw std::out_of_range("no Yeadon configuration angle " + std::string(name));
  return angles[*i];
}

double Configuration::operator[](std::string_view name) const {
  return const_cast<Configuration&>(*this)[name];
}

Measurements read_measurements(std::string_view text, const std::string& file) {
  FieldErrors errors;
  const auto entries = read_colon_file(text, file, errors);
  Measurements m;
  std::array<bool, 95> seen{};
  std::optional<double> factor;
  for (const auto& e : entries) {
    const std::string f = at(file, e.line, e.name);
    if (e.name == "measurementconversionfactor") {
      if (e.value <= 0)
        errors.add(f, format_number(e.value), "must be positive (metres per unit of the measurements)");
      else
        factor = e.value;
    } else if (e.name == "totalmass") {
      m.total_mass = e.value;  // <= 0: not measured, as the package reads it
    } else if (const auto i = measurement_index(e.name)) {
      seen[*i] = true;
      if (e.value <= 0)
        errors.add(f, format_number(e.value), "a measurement must be positive");
      else
        m.values[*i] = e.value;
    } else {
      errors.add(f, format_number(e.value),
                 "unknown name: a Yeadon measurement file holds the 95 measurements (Ls1L ... Lk6d), "
                 "measurementconversionfactor and totalmass");
    }
  }
  if (!factor) {
    bool given = false;
    for (const auto& e : entries) given = given || e.name == "measurementconversionfactor";
    if (!given) errors.add(file + ": measurementconversionfactor", "missing", "required (1 for metres, 0.01 for cm)");
  }
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (!seen[i]) errors.add(file + ": " + std::string(kMeasurementNames[i]), "missing", "required measurement");
  errors.throw_if_any();
  for (double& v : m.values) v *= *factor;
  return m;
}

Configuration read_configuration(std::string_view text, const std::string& file) {
  FieldErrors errors;
  const auto entries = read_colon_file(text, file, errors);
  Configuration c;
  std::array<bool, 21> seen{};
  for (const auto& e : entries) {
    const std::string f = at(file, e.line, e.name);
    const auto i = configuration_index(current_name(e.name));
    if (!i) {
      errors.add(f, format_number(e.value),
                 "unknown name: a Yeadon configuration file holds the 21 angles (somersault ... K1K2flexion)");
      continue;
    }
    if (seen[*i]) {
      errors.add(f, format_number(e.value), "given twice (also under its older name)");
      continue;
    }
    seen[*i] = true;
    const auto [lo, hi] = kConfigurationRanges[*i];
    if (e.value < lo || e.value > hi) {
      errors.add(f, format_number(e.value),
                 "must be in [" + format_number(lo) + ", " + format_number(hi) + "] rad (the joint's range)");
      continue;
    }
    c.angles[*i] = e.value;
  }
  for (std::size_t i = 0; i < seen.size(); ++i)
    if (!seen[i]) errors.add(file + ": " + std::string(kConfigurationNames[i]), "missing", "required angle");
  errors.throw_if_any();
  return c;
}

Human::Human(const Measurements& m, DensitySet densities, bool symmetric, YeadonVariant variant)
    : meas_(m), densities_(densities), variant_(variant) {
  if (symmetric) {  // left (La, Lj) and right (Lb, Lk) limbs averaged
    for (std::size_t i = 0; i < 18; ++i) {
      const double avg = 0.5 * (meas_.values[21 + i] + meas_.values[39 + i]);
      meas_.values[21 + i] = meas_.values[39 + i] = avg;
    }
    for (std::size_t i = 0; i < 19; ++i) {
      const double avg = 0.5 * (meas_.values[57 + i] + meas_.values[76 + i]);
      meas_.values[57 + i] = meas_.values[76 + i] = avg;
    }
  }
  build(1.0);
  if (m.total_mass > 0) {  // every density scaled by one factor: masses and moments with it
    double total = 0;
    for (const auto& s : solids_) total += s.mass;
    scale_ = m.total_mass / total;
    for (auto& s : solids_) {
      s.mass *= scale_;
      s.moments *= scale_;
    }
  }
}

void Human::build(double scale) {
  scale_ = scale;
  const auto& M = meas_;
  const double* dens = kDensity[static_cast<int>(densities_)];
  auto D = [&](Seg s) { return dens[s] * scale; };
  const YeadonVariant v = variant_;

  // Torso: levels Ls0 (hip joint centre) ... Ls7 (above the ear), Ls8 the top of the head.
  std::array<Stadium, 9> Ls;
  Ls[0] = from_perimeter_width(M("Ls0p"), M("Ls0w"));
  Ls[1] = from_perimeter_width(M("Ls1p"), M("Ls1w"));
  Ls[2] = from_perimeter_width(M("Ls2p"), M("Ls2w"));
  Ls[3] = from_perimeter_width(M("Ls3p"), M("Ls3w"));
  Ls[4] = from_depth_width(M("Ls4d"), M("Ls4w"));
  const double r5 = 0.57 * Ls[4].r;  // acromion: estimated from the shoulder level
  Ls[5] = {r5, Ls[4].width / 2 - r5, 2 * (Ls[4].width / 2 - r5) + 2 * r5};
  if (Ls[5].t < 0) throw ValidationError({{"Ls4d", format_number(M("Ls4d")), "gives an acromion stadium of negative width"}});
  Ls[6] = from_perimeter(M("Ls5p"));  // bottom of the neck
  Ls[7] = from_perimeter(M("Ls6p"));
  Ls[8] = from_perimeter(M("Ls7p"));
  const double Lz[] = {0, M("Ls1L"), M("Ls2L"), M("Ls3L"), M("Ls4L"), M("Ls5L")};
  const Seg torso_density[] = {kAbdomenPelvis, kAbdomenPelvis, kThorax, kThorax, kShoulders};
  for (int i = 0; i < 5; ++i)
    solids_[static_cast<std::size_t>(i)] = stadium_solid(D(torso_density[i]), Ls[static_cast<std::size_t>(i)],
                                                         Ls[static_cast<std::size_t>(i) + 1], Lz[i + 1] - Lz[i], v);
  solids_[5] = stadium_solid(D(kHeadNeck), Ls[6], Ls[7], M("Ls6L"), v);
  solids_[6] = stadium_solid(D(kHeadNeck), Ls[7], Ls[8], M("Ls7L") - M("Ls6L"), v);
  solids_[7] = semi_ellipsoid(D(kHeadNeck), M("Ls7p"), M("Ls8L") - M("Ls7L"));
  shoulder_width_ = Ls[4].width;
  hip_width_ = Ls[0].t + Ls[0].r;

  // Arms: levels 0 (shoulder) ... 7 (fingernails); each solid from level i+1 (its base, the
  // distal end) to level i. The package builds both arms from the left arm's stadia (the same
  // when symmetric).
  auto arm = [&](char side, int first, char stadia) {
    auto L = [&](const char* n) { const char k[] = {'L', side, n[0], n[1]}; return M(std::string_view(k, 4)); };
    auto S = [&](const char* n) { const char k[] = {'L', stadia, n[0], n[1]}; return M(std::string_view(k, 4)); };
    std::array<Stadium, 8> st = {from_perimeter(S("0p")),
                                 from_perimeter(S("1p")),
                                 from_perimeter(S("2p")),
                                 from_perimeter(S("3p")),
                                 from_perimeter_width(S("4p"), S("4w")),
                                 from_perimeter_width(S("5p"), S("5w")),
                                 from_perimeter_width(S("6p"), S("6w")),
                                 from_perimeter_width(S("7p"), S("7w"))};
    const double h[] = {L("2L") * 0.5,        L("2L") - L("2L") * 0.5, L("3L") - L("2L"), L("4L") - L("3L"),
                        L("5L"),              L("6L") - L("5L"),       L("7L") - L("6L")};
    const Seg dens_of[] = {kUpperArm, kUpperArm, kForearm, kForearm, kHand, kHand, kHand};
    for (std::size_t i = 0; i < 7; ++i)
      solids_[static_cast<std::size_t>(first) + i] = stadium_solid(D(dens_of[i]), st[i + 1], st[i], h[i], v);
  };
  arm('a', kA, 'a');
  arm('b', kB, 'a');

  // Legs: levels 0 (hip) ... 9 (toe nails).
  auto leg = [&](char side, int first) {
    auto L = [&](const char* n) { const char k[] = {'L', side, n[0], n[1]}; return M(std::string_view(k, 4)); };
    std::array<Stadium, 10> st = {circle(0.5 * std::sqrt(std::abs(Ls[0].r * Ls[0].width))),
                                  from_perimeter(L("1p")),
                                  from_perimeter(L("2p")),
                                  from_perimeter(L("3p")),
                                  from_perimeter(L("4p")),
                                  from_perimeter(L("5p")),
                                  from_perimeter_width(L("6p"), L("6d"), true),
                                  from_perimeter(L("7p")),
                                  from_perimeter_width(L("8p"), L("8w")),
                                  from_perimeter_width(L("9p"), L("9w"))};
    const double mid_thigh = (L("3L") + L("1L")) * 0.5, arch = (L("8L") + L("6L")) * 0.5;
    const double h[] = {L("1L"),           mid_thigh - L("1L"), L("3L") - mid_thigh, L("4L") - L("3L"), L("5L") - L("4L"),
                        L("6L"),           arch - L("6L"),      L("8L") - arch,      L("9L") - L("8L")};
    const Seg dens_of[] = {kThigh, kThigh, kThigh, kLowerLeg, kLowerLeg, kFoot, kFoot, kFoot, kFoot};
    for (std::size_t i = 0; i < 9; ++i)
      solids_[static_cast<std::size_t>(first) + i] = stadium_solid(D(dens_of[i]), st[i + 1], st[i], h[i], v);
  };
  leg('j', kJ);
  leg('k', kK);
  for (const auto& s : solids_)
    if (!(s.mass > 0) || !std::isfinite(s.zcom))
      throw ValidationError({{"measurements", "", "give a solid of Yeadon's model with no positive mass"}});
}

namespace {

struct Placed {
  Eigen::Matrix3d R;    // segment axes to global
  Eigen::Vector3d pos;  // centre of the segment's first stadium (the joint)
};

}  // namespace

// The segments' frames, and each solid's position, for a configuration.
struct Pose {
  std::array<Eigen::Matrix3d, 40> R;
  std::array<Eigen::Vector3d, 40> base;  // origin of each solid (its base stadium's centre)
  Eigen::Vector3d left_heel, left_hand, left_elbow_axis;
};

static Pose pose_of(const std::array<Human::Solid, 40>& solids, double shoulder_width, double hip_width,
                    const Configuration& c) {
  Pose p;
  const auto& a = c.angles;
  // Stacks solids [first, first+n) from `pos` along +z (torso) or -z (limbs, base distal).
  auto stack = [&](int first, int n, const Placed& seg, bool up) {
    Eigen::Vector3d at = seg.pos;
    const Eigen::Vector3d z = seg.R.col(2);
    for (int i = first; i < first + n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      p.R[k] = seg.R;
      if (up) {
        p.base[k] = at;
        at += solids[k].height * z;
      } else {
        at -= solids[k].height * z;
        p.base[k] = at;
      }
    }
    return at;  // the segment's far end
  };
  const Placed P{euler123(a[0], a[1], a[2]), Eigen::Vector3d::Zero()};
  const Placed T{P.R * euler123(a[3], a[4], 0), stack(0, 2, P, true)};
  const Placed C{T.R * euler123(a[6], 0, a[5]), stack(2, 1, T, true)};
  stack(3, 5, C, true);
  const Eigen::Vector3d s3 = C.pos;
  const double h3 = solids[3].height;
  const Placed A1{C.R * euler123(a[7], a[8], a[9]), s3 + C.R * Eigen::Vector3d(shoulder_width / 2, 0, h3)};
  const Placed A2{A1.R * euler123(a[13], 0, 0), stack(kA, 2, A1, false)};
  stack(kA + 2, 5, A2, false);
  const Placed B1{C.R * euler123(a[10], a[11], a[12]), s3 + C.R * Eigen::Vector3d(-shoulder_width / 2, 0, h3)};
  const Placed B2{B1.R * euler123(a[14], 0, 0), stack(kB, 2, B1, false)};
  stack(kB + 2, 5, B2, false);
  const Placed J1{P.R * euler123(a[15], a[16], 0), P.R * Eigen::Vector3d(hip_width / 2, 0, 0)};
  const Placed J2{J1.R * euler123(a[19], 0, 0), stack(kJ, 3, J1, false)};
  stack(kJ + 3, 6, J2, false);
  const Placed K1{P.R * euler123(a[17], a[18], 0), P.R * Eigen::Vector3d(-hip_width / 2, 0, 0)};
  const Placed K2{K1.R * euler123(a[20], 0, 0), stack(kK, 3, K1, false)};
  stack(kK + 3, 6, K2, false);
  p.left_heel = p.base[kJ + 5];  // ankle (j5's far end is its base: the heel level)
  p.left_hand = p.base[kA + 4];  // the a4 solid (wrist to base of thumb) ends at its base
  p.left_elbow_axis = A1.R.col(0);
  return p;
}

loads::RigidBody Human::body(const Configuration& cfg) const {
  const Pose p = pose_of(solids_, shoulder_width_, hip_width_, cfg);
  // Segment by segment (P, T, C, A1, A2, B1, B2, J1, J2, K1, K2: solids [first, end)): the
  // segment's inertia about its mass centre in its own axes, then rotated into the global frame
  // (the package rotates the whole segment's inertia, with its solids' parallel-axis terms, the
  // other way: R^T L R instead of R L R^T).
  static constexpr int kSegments[][2] = {{0, 2},   {2, 3},   {3, 8},   {8, 10},  {10, 15}, {15, 17},
                                         {17, 22}, {22, 25}, {25, 31}, {31, 34}, {34, 40}};
  struct Part {
    double mass;
    Eigen::Vector3d com;
    Eigen::Matrix3d inertia;
  };
  std::array<Part, 11> parts{};
  std::array<Eigen::Vector3d, 40> com;
  loads::RigidBody out;
  for (std::size_t s = 0; s < 11; ++s) {
    const auto lo = static_cast<std::size_t>(kSegments[s][0]), hi = static_cast<std::size_t>(kSegments[s][1]);
    Part& part = parts[s];
    part.mass = 0;
    part.com.setZero();
    for (std::size_t i = lo; i < hi; ++i) {
      com[i] = p.base[i] + solids_[i].zcom * p.R[i].col(2);
      part.mass += solids_[i].mass;
      part.com += solids_[i].mass * com[i];
    }
    part.com /= part.mass;
    const Eigen::Matrix3d& R = p.R[lo];
    Eigen::Matrix3d local = Eigen::Matrix3d::Zero();
    for (std::size_t i = lo; i < hi; ++i)
      local += Eigen::Matrix3d(solids_[i].moments.asDiagonal()) +
               loads::point_inertia(solids_[i].mass, R.transpose() * (com[i] - part.com));
    part.inertia = variant_ == YeadonVariant::package ? Eigen::Matrix3d(R.transpose() * local * R)
                                                      : Eigen::Matrix3d(R * local * R.transpose());
    out.mass += part.mass;
    out.com += part.mass * part.com;
  }
  out.com /= out.mass;
  for (const auto& part : parts) out.inertia += part.inertia + loads::point_inertia(part.mass, part.com - out.com);
  return out;
}

namespace {

// Rx(a) Ry(b) Rz(c) from sines and cosines (the placement's solve evaluates it often).
Eigen::Matrix3d euler123_fast(double a, double b, double c) {
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b), cc = std::cos(c),
               sc = std::sin(c);
  Eigen::Matrix3d R;
  R << cb * cc, -cb * sc, sb, sa * sb * cc + ca * sc, -sa * sb * sc + ca * cc, -sa * cb, -ca * sb * cc + sa * sc,
      ca * sb * sc + sa * cc, ca * cb;
  return R;
}

}  // namespace

// The chains pelvis-thorax-chest-left arm and pelvis-left leg only (the same positions as
// pose_of, without the other solids).
Human::Landmarks Human::landmarks(const Configuration& cfg) const {
  const auto& a = cfg.angles;
  auto h = [&](int lo, int hi) {
    double sum = 0;
    for (int i = lo; i < hi; ++i) sum += solids_[static_cast<std::size_t>(i)].height;
    return sum;
  };
  const Eigen::Matrix3d RP = euler123_fast(a[0], a[1], a[2]);
  const Eigen::Matrix3d RT = RP * euler123_fast(a[3], a[4], 0);
  const Eigen::Matrix3d RC = RT * euler123_fast(a[6], 0, a[5]);
  const Eigen::Vector3d chest = RP.col(2) * h(0, 2) + RT.col(2) * h(2, 3);
  const Eigen::Vector3d shoulder = chest + RC * Eigen::Vector3d(shoulder_width_ / 2, 0, solids_[3].height);
  const Eigen::Matrix3d RA1 = RC * euler123_fast(a[7], a[8], a[9]);
  const Eigen::Vector3d elbow = shoulder - RA1.col(2) * h(kA, kA + 2);
  const Eigen::Matrix3d RA2 = RA1 * euler123_fast(a[13], 0, 0);
  const Eigen::Vector3d hand = elbow - RA2.col(2) * h(kA + 2, kA + 5);
  const Eigen::Vector3d hip = RP * Eigen::Vector3d(hip_width_ / 2, 0, 0);
  const Eigen::Matrix3d RJ1 = RP * euler123_fast(a[15], a[16], 0);
  const Eigen::Vector3d knee = hip - RJ1.col(2) * h(kJ, kJ + 3);
  const Eigen::Matrix3d RJ2 = RJ1 * euler123_fast(a[19], 0, 0);
  const Eigen::Vector3d heel = knee - RJ2.col(2) * h(kJ + 3, kJ + 6);
  return {heel, hand, RA1.col(0)};
}

}  // namespace bikestab::rider
