#include "core/files/bp_bicycle.h"

#include <unsupported/Eigen/AutoDiff>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <vector>

#include "core/files/bp_text.h"

namespace bikestab::files {

namespace {

constexpr double kPi = std::numbers::pi;

// The errors of check(Params) named where the file gives the value (or the file alone for a
// computed parameter).
void add_param_errors(UncertainParams& out, const TextFile& f, bool computed, FieldErrors& errors) {
  out.realised = out.value;
  out.corrections = realise_pitch_inertias(out.realised);
  for (FieldError e : check(out.realised)) {
    e.field = computed ? f.file + ": " + e.field + " (computed)" : f.field(e.field);
    errors.add(std::move(e.field), std::move(e.value), std::move(e.message));
  }
}

bool is_part_name(std::string_view n) {
  static const std::set<std::string, std::less<>> names = {"mG",   "xG",   "zG",   "IGxx", "IGyy", "IGzz", "IGxz",
                                                           "mS",   "xS",   "zS",   "ISxx", "ISyy", "ISzz",
                                                           "ISxz", "yG",   "yS"};
  return names.count(n) > 0;
}

}  // namespace

std::vector<Correction> realise_pitch_inertias(Params& p) {
  std::vector<Correction> out;
  auto fix = [&](const char* name, double xx, double zz, double xz, double& yy) {
    if (!std::isfinite(xx) || !std::isfinite(zz) || !std::isfinite(xz) || !std::isfinite(yy)) return;
    const double mean = (xx + zz) / 2, r = std::hypot((xx - zz) / 2, xz);
    const double lmax = mean + r, lmin = mean - r;
    if (!(lmin > 0)) return;  // not positive definite: an error, not a correction
    const double lo = lmax - lmin, hi = lmax + lmin;
    if (yy >= lo && yy <= hi) return;
    const double used = yy < lo ? lo : hi;
    out.push_back({name, yy, used,
                   "the principal moments break the triangle inequality (a measurement error), which no rigid body "
                   "can have; the pitch inertia is moved to the nearest realisable value. It does not enter the "
                   "linearised equations about upright straight running: the matrices and bands are unchanged"});
    yy = used;
  };
  fix("IByy", p.IBxx, p.IBzz, p.IBxz, p.IByy);
  fix("IHyy", p.IHxx, p.IHzz, p.IHxz, p.IHyy);
  return out;
}

UncertainParams read_benchmark_txt(std::string_view text, const std::string& file, bool apply_rules) {
  FieldErrors errors;
  const TextFile f = read_text_file(text, file, errors);
  UncertainParams out;
  std::array<bool, Params::kCount> given{};
  for (const TextEntry& e : f.entries) {
    const std::string field = f.file + ":" + std::to_string(e.line) + ": " + e.name;
    if (e.values.size() != 1) {
      errors.add(field, std::to_string(e.values.size()) + " values", "a single number");
      continue;
    }
    const Measured m = e.values.front();
    if (const auto i = param_index(e.name)) {
      if (given[*i]) {
        errors.add(field, format_number(m.value), "the parameter is given twice (lam and lambda)");
        continue;
      }
      given[*i] = true;
      out.value[*i] = m.value;
      out.std[*i] = m.std;
    } else if (e.name == "yB" || e.name == "yH") {
      if (m.value != 0)
        errors.add(field, format_number(m.value), "the bicycle is laterally symmetric: a lateral position is 0");
    } else if (e.name == "IRzz" || e.name == "IFzz") {
      // compared once every name is read, below
    } else if (!is_part_name(e.name)) {
      errors.add(field, format_number(m.value),
                 "unknown name: a Benchmark.txt gives the 26 benchmark parameters (w, c, lam, g, rR, mR, IRxx, IRyy, "
                 "xB, zB, mB, IBxx, IByy, IBzz, IBxz, xH, zH, mH, IHxx, IHyy, IHzz, IHxz, rF, mF, IFxx, IFyy)");
    }
  }
  for (std::size_t i = 0; i < Params::kCount; ++i)
    if (!given[i]) errors.add(f.field(kParamNames[i]), "missing", "the file must give this parameter");
  for (const auto& [zz, xx] : {std::pair<const char*, std::size_t>{"IRzz", 6}, {"IFzz", 24}}) {
    const TextEntry* e = f.find(zz);
    if (e && e->values.size() == 1 && given[xx] && e->values[0].value != out.value[xx])
      errors.add(f.field(zz), format_number(e->values[0].value),
                 std::string("a wheel is axisymmetric: ") + zz + " equals " + std::string(kParamNames[xx]));
  }
  if (errors.empty() && apply_rules) add_param_errors(out, f, false, errors);
  if (!apply_rules) out.realised = out.value;
  errors.throw_if_any();
  return out;
}

// ---- Measured.txt ----

namespace {

using AD = Eigen::AutoDiffScalar<Eigen::VectorXd>;

// The file's numbers as AD variables: every number of every line is one independent variable
// (a list's value is the mean of its numbers).
class Inputs {
 public:
  Inputs(const TextFile& f, FieldErrors& errors) : f_(f), errors_(errors) {
    for (const TextEntry& e : f.entries) {
      first_[e.name] = n_;
      n_ += static_cast<int>(e.values.size());
      for (const Measured& m : e.values) std_.push_back(m.std);
    }
  }
  bool has(std::string_view name) const { return f_.find(name) != nullptr; }
  // The value; an error (and NaN) when absent.
  AD get(const std::string& name) {
    const TextEntry* e = f_.find(name);
    if (!e) {
      errors_.add(f_.field(name), "missing", "the file must give this value");
      return AD(std::nan(""), Eigen::VectorXd::Zero(n_));
    }
    AD sum(0.0, Eigen::VectorXd::Zero(n_));
    const int first = first_.at(name);
    for (std::size_t k = 0; k < e->values.size(); ++k) {
      AD v(e->values[k].value, n_, first + static_cast<int>(k));
      sum += v;
    }
    return sum / static_cast<double>(e->values.size());
  }
  // The value, which must be > 0 (a period, a mass, a length, a count).
  AD positive(const std::string& name, std::string_view what) {
    AD v = get(name);
    if (has(name) && !(v.value() > 0))
      errors_.add(f_.field(name), format_number(v.value()), std::string(what) + " must be positive");
    return v;
  }
  int size() const { return n_; }
  const std::vector<double>& stds() const { return std_; }

 private:
  const TextFile& f_;
  FieldErrors& errors_;
  std::map<std::string, int, std::less<>> first_;
  std::vector<double> std_;
  int n_ = 0;
};

AD constant_like(double v, const AD& like) { return AD(v, Eigen::VectorXd::Zero(like.derivatives().size())); }

// I = (T / 2 pi)^2 m g l - m l^2: a body of mass m swinging about an axis at l from its mass
// centre with period T.
AD compound_pendulum(const AD& m, const AD& g, const AD& l, const AD& T) {
  const AD t = T / (2 * kPi);
  return t * t * m * g * l - m * l * l;
}

// One hanging part (B, H, S, G): its mass-centre lines and torsional periods.
struct Part {
  std::vector<AD> slope, intercept, beta, inertia;
};

// The mass centre from the lines z = m x + b through it: the mean of the intersections of every
// pair of lines.
std::pair<AD, AD> centre_of_mass(const Part& p) {
  const std::size_t n = p.slope.size();
  AD x = constant_like(0, p.slope[0]), z = x;
  int pairs = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const AD xi = (p.intercept[i] - p.intercept[j]) / (p.slope[j] - p.slope[i]);
      x += xi;
      z += p.slope[i] * xi + p.intercept[i];
      ++pairs;
    }
  return {x / double(pairs), z / double(pairs)};
}

// Ixx, Ixz, Izz from the moments J_i about axes at angle beta_i in the x-z plane,
// J_i = cos^2 Ixx - 2 sin cos Ixz + sin^2 Izz, by least squares (exact for three orientations).
std::array<AD, 3> planar_inertia(const Part& p) {
  std::array<std::array<AD, 3>, 3> N;
  std::array<AD, 3> r;
  const AD zero = constant_like(0, p.beta[0]);
  for (auto& row : N) row.fill(zero);
  r.fill(zero);
  for (std::size_t k = 0; k < p.beta.size(); ++k) {
    const AD s = sin(p.beta[k]), c = cos(p.beta[k]);
    const std::array<AD, 3> a = {c * c, -2 * s * c, s * s};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) N[i][j] += a[i] * a[j];
      r[i] += a[i] * p.inertia[k];
    }
  }
  auto det = [](const std::array<std::array<AD, 3>, 3>& m) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  };
  const AD d = det(N);
  std::array<AD, 3> out;
  for (int col = 0; col < 3; ++col) {
    auto m = N;
    for (int i = 0; i < 3; ++i) m[i][col] = r[i];
    out[col] = det(m) / d;
  }
  return out;  // Ixx, Ixz, Izz
}

// lam from the perpendicular distances: sin(lam)(a + b) - c cos(lam) = rF - rR, solved by Newton
// on the values, its derivatives by the implicit function theorem.
AD steer_tilt_from_abc(const AD& rF, const AD& rR, const AD& a, const AD& b, const AD& c) {
  const double A = a.value() + b.value(), C = c.value(), D = rF.value() - rR.value();
  double lam = std::atan(C / A);
  for (int it = 0; it < 100; ++it) {
    const double f = std::sin(lam) * A - C * std::cos(lam) - D;
    const double fp = std::cos(lam) * A + C * std::sin(lam);
    const double step = f / fp;
    lam -= step;
    if (std::abs(step) <= 1e-16 * std::max(1.0, std::abs(lam))) break;
  }
  const AD lamc = constant_like(lam, a);
  const AD F = sin(lamc) * (a + b) - c * cos(lamc) - (rF - rR);
  const double Fl = std::cos(lam) * A + C * std::sin(lam);
  return AD(lam, -F.derivatives() / Fl);
}

bool known_measured_name(std::string_view n) {
  static const std::set<std::string, std::less<>> names = {
      // wheels, calibration rod, gravity, masses
      "dF", "dR", "nF", "nR", "mB", "mF", "mR", "mH", "mS", "mG", "g", "lP", "mP", "dP", "TtP1", "lF", "lR", "TcF1",
      "TcR1", "TtF1", "TtR1", "TcB1", "TcH1", "TcS1", "TcG1",
      // geometry: w, gamma, f or the perpendicular distances
      "w", "gamma", "f", "h1", "h2", "h3", "h4", "h5", "d1", "d2", "d3", "d4", "d",
      // the split front frame's handlebar reference
      "h6", "h7", "d5", "d6", "l",
      // a flywheel in the front wheel (Gyro): not in the 26 parameters
      "mD", "TcD1", "TtD1",
      // the rider's placement on the bicycle (read by the rider model), the lateral force point
      "lcs", "hbb", "lsp", "lst", "lamst", "whb", "LhbF", "LhbR", "xcl", "zcl", "ds1", "ds3"};
  if (names.count(n)) return true;
  // a<P><k>, alpha<P><k>, Tt<P><k> for the hanging parts P = B, H, S, G
  for (std::string_view prefix : {"alpha", "a", "Tt"}) {
    if (n.substr(0, prefix.size()) != prefix || n.size() < prefix.size() + 2) continue;
    const std::string_view rest = n.substr(prefix.size());
    if (std::string_view("BHSG").find(rest[0]) == std::string_view::npos) continue;
    bool digits = true;
    for (char ch : rest.substr(1)) digits = digits && ch >= '0' && ch <= '9';
    if (digits) return true;
  }
  return false;
}

}  // namespace

UncertainParams read_measured_txt(std::string_view text, const std::string& file) {
  FieldErrors errors;
  const TextFile f = read_text_file(text, file, errors);
  errors.throw_if_any();
  for (const TextEntry& e : f.entries)
    if (!known_measured_name(e.name))
      errors.add(f.file + ":" + std::to_string(e.line) + ": " + e.name, "unknown name",
                 "not a measurement of a Measured.txt (docs/BICYCLEPARAMETERS.md lists them)");
  Inputs in(f, errors);
  const bool split = in.has("mS") || in.has("mG") || in.has("alphaS1") || in.has("alphaG1");

  const AD g = in.positive("g", "gravity");
  const AD rF = in.positive("dF", "a rolled distance") / (2 * kPi * in.positive("nF", "a number of rotations"));
  const AD rR = in.positive("dR", "a rolled distance") / (2 * kPi * in.positive("nR", "a number of rotations"));
  AD lam, w, offset;
  if (in.has("w") || in.has("gamma") || in.has("f")) {
    lam = kPi / 180 * (90 - in.get("gamma"));
    w = in.positive("w", "the wheelbase");
    offset = in.get("f");
  } else {
    const AD h1 = in.get("h1"), h2 = in.get("h2"), h3 = in.get("h3"), h4 = in.get("h4"), h5 = in.get("h5");
    const AD d1 = in.get("d1"), d2 = in.get("d2"), d3 = in.get("d3"), d4 = in.get("d4"), d = in.get("d");
    const AD a = h1 + h2 - h3 + 0.5 * d1 - 0.5 * d2;
    const AD b = h4 - 0.5 * d3 - h5 + 0.5 * d4;
    const AD s = d + 0.5 * (d2 + d3);
    const AD c2 = s * s - (a - b) * (a - b);
    if (errors.empty() && !(c2.value() > 0))
      errors.add(f.field("d"), format_number(d.value()),
                 "the perpendicular distances do not close: (d + (d2 + d3)/2)^2 must exceed (a - b)^2");
    errors.throw_if_any();
    const AD c = sqrt(c2);
    lam = steer_tilt_from_abc(rF, rR, a, b, c);
    w = (a + b) * cos(lam) + c * sin(lam);
    offset = b;
  }
  // handlebar reference point of a split front frame, from the front wheel centre
  AD u1 = constant_like(0, g), u2 = u1;
  if (split) {
    const AD r5 = in.get("d5") / 2, r6 = in.get("d6") / 2;
    const AD l1 = in.get("h7") - in.get("h6") + r5 - r6;
    const AD l0 = in.get("l") - r5 - r6;
    if (errors.empty() && !(std::abs(l1.value()) < l0.value()))
      errors.add(f.field("l"), format_number(in.get("l").value()),
                 "the handlebar reference is farther from the front axle than l allows");
    errors.throw_if_any();
    const AD l2 = l0 * cos(asin(l1 / l0));
    u1 = l2 * sin(lam) - l1 * cos(lam);
    u2 = u1 / tan(lam) + l1 / sin(lam);
  }
  // torsional pendulum stiffness from the calibration rod (a solid cylinder about a diameter)
  const AD mP = in.positive("mP", "a mass"), lP = in.positive("lP", "a length"), dP = in.positive("dP", "a length");
  const AD TtP = in.positive("TtP1", "a period");
  errors.throw_if_any();
  const AD IP = mP / 12 * (3 * (dP / 2) * (dP / 2) + lP * lP);
  const AD k = 4 * kPi * kPi * IP / (TtP * TtP);
  auto torsional = [&](const AD& T) { return k * T * T / (4 * kPi * kPi); };

  std::map<char, Part> parts;
  for (char P : split ? std::string("BGS") : std::string("BH")) {
    Part part;
    for (int i = 1; in.has(std::string("alpha") + P + std::to_string(i)); ++i) {
      const std::string n = std::string(1, P) + std::to_string(i);
      const AD alpha = in.get("alpha" + n), a = in.get("a" + n);
      const AD T = in.positive("Tt" + n, "a period");
      const AD beta = lam - alpha * (kPi / 180);
      const AD cb = cos(beta);
      AD b;
      if (P == 'B')
        b = -a / cb - rR;
      else if (P == 'G')
        b = -a / cb - (rF + u2) + (w - u1) * tan(beta);
      else
        b = -a / cb - rF + w * tan(beta);
      part.slope.push_back(-tan(beta));
      part.intercept.push_back(b);
      part.beta.push_back(beta);
      part.inertia.push_back(torsional(T));
    }
    if (part.slope.size() < 3)
      errors.add(f.field(std::string("alpha") + P + std::to_string(part.slope.size() + 1)), "missing",
                 std::string("the part ") + P + " must be hung in at least three orientations (alpha, a, Tt)");
    parts[P] = std::move(part);
  }
  const AD mB = in.positive("mB", "a mass"), mR = in.positive("mR", "a mass"), mF = in.positive("mF", "a mass");
  const AD lF = in.positive("lF", "a length"), lR = in.positive("lR", "a length");
  const AD TcF = in.positive("TcF1", "a period"), TcR = in.positive("TcR1", "a period");
  const AD TcB = in.positive("TcB1", "a period");
  const AD TtF = in.positive("TtF1", "a period"), TtR = in.positive("TtR1", "a period");
  AD mH, mS, mG, TcS, TcG, TcH;
  if (split) {
    mS = in.positive("mS", "a mass");
    mG = in.positive("mG", "a mass");
    TcS = in.positive("TcS1", "a period");
    TcG = in.positive("TcG1", "a period");
  } else {
    mH = in.positive("mH", "a mass");
    TcH = in.positive("TcH1", "a period");
  }
  errors.throw_if_any();

  struct Body {
    AD x, z, Ixx, Iyy, Izz, Ixz;
  };
  auto body = [&](char P, const AD& m, const AD& Tc, const AD& px, const AD& pz) {
    Body out;
    std::tie(out.x, out.z) = centre_of_mass(parts[P]);
    const auto I = planar_inertia(parts[P]);
    out.Ixx = I[0];
    out.Ixz = I[1];
    out.Izz = I[2];
    const AD dx = out.x - px, dz = out.z - pz;
    out.Iyy = compound_pendulum(m, g, sqrt(dx * dx + dz * dz), Tc);
    return out;
  };
  const AD zero = constant_like(0, g);
  const Body B = body('B', mB, TcB, zero, -rR);  // hung about the rear axle
  Body H;
  if (split) {
    const Body S = body('S', mS, TcS, w, -rF);  // the fork about the front axle
    const Body G = body('G', mG, TcG, w - u1, -rF - u2);  // the handlebar about its reference
    mH = mS + mG;
    H.x = (mS * S.x + mG * G.x) / mH;
    H.z = (mS * S.z + mG * G.z) / mH;
    const AD dSx = S.x - H.x, dSz = S.z - H.z, dGx = G.x - H.x, dGz = G.z - H.z;
    H.Ixx = S.Ixx + G.Ixx + mS * dSz * dSz + mG * dGz * dGz;
    H.Iyy = S.Iyy + G.Iyy + mS * (dSx * dSx + dSz * dSz) + mG * (dGx * dGx + dGz * dGz);
    H.Izz = S.Izz + G.Izz + mS * dSx * dSx + mG * dGx * dGx;
    H.Ixz = S.Ixz + G.Ixz - mS * dSx * dSz - mG * dGx * dGz;
  } else {
    H = body('H', mH, TcH, w, -rF);  // about the front axle
  }
  const AD c = (rF * sin(lam) - offset) / cos(lam);

  const std::array<const AD*, Params::kCount> result = {
      &w,     &c,     &lam,   &g,     &rR,    &mR, nullptr, nullptr, &B.x, &B.z, &mB,
      &B.Ixx, &B.Iyy, &B.Izz, &B.Ixz, &H.x,   &H.z, &mH,    &H.Ixx,  &H.Iyy, &H.Izz,
      &H.Ixz, &rF,    &mF,    nullptr, nullptr};
  const AD IRxx = torsional(TtR), IRyy = compound_pendulum(mR, g, lR, TcR);
  const AD IFxx = torsional(TtF), IFyy = compound_pendulum(mF, g, lF, TcF);
  Eigen::MatrixXd J(Params::kCount, in.size());
  UncertainParams out;
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    const AD* v = result[i];
    if (i == 6) v = &IRxx;
    if (i == 7) v = &IRyy;
    if (i == 24) v = &IFxx;
    if (i == 25) v = &IFyy;
    out.value[i] = v->value();
    J.row(static_cast<Eigen::Index>(i)) = v->derivatives().transpose();
  }
  Eigen::VectorXd s2(in.size());
  for (int i = 0; i < in.size(); ++i) s2[i] = in.stds()[static_cast<std::size_t>(i)] * in.stds()[static_cast<std::size_t>(i)];
  const ParamCovariance cov = J * s2.asDiagonal() * J.transpose();
  for (std::size_t i = 0; i < Params::kCount; ++i)
    out.std[i] = std::sqrt(cov(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)));
  out.covariance = cov;
  add_param_errors(out, f, true, errors);
  errors.throw_if_any();
  return out;
}

std::string write_benchmark_txt(const Params& p, const Params* std) {
  std::vector<std::pair<std::string, Measured>> entries;
  for (std::size_t i = 0; i < Params::kCount; ++i)
    entries.emplace_back(std::string(kParamNames[i]), Measured{p[i], std ? (*std)[i] : 0.0});
  return write_text_file(entries);
}

std::string bicycleparameters_file(const std::string& folder, const std::string& name, const std::string& field,
                                   bool prefer_measured) {
  namespace fs = std::filesystem;
  const fs::path bike = fs::path(folder) / "bicycles" / name;
  const fs::path bench = bike / "Parameters" / (name + "Benchmark.txt");
  const fs::path meas = bike / "RawData" / (name + "Measured.txt");
  std::error_code ec;
  const bool has_bench = fs::is_regular_file(bench, ec), has_meas = fs::is_regular_file(meas, ec);
  if (!has_bench && !has_meas)
    throw ValidationError({{field, folder + ":" + name,
                            "a BicycleParameters data folder holds bicycles/<Name>/Parameters/<Name>Benchmark.txt "
                            "or bicycles/<Name>/RawData/<Name>Measured.txt; neither is there"}});
  return ((has_meas && (prefer_measured || !has_bench)) ? meas : bench).string();
}

FolderBicycle read_bicycleparameters_folder(const std::string& folder, const std::string& name,
                                            const std::string& field, bool prefer_measured) {
  const std::filesystem::path p = bicycleparameters_file(folder, name, field, prefer_measured);
  std::ifstream is(p, std::ios::binary);
  std::ostringstream s;
  s << is.rdbuf();
  const std::string label = p.filename().string();
  const bool meas = label.ends_with("Measured.txt");
  return {p.string(), meas ? read_measured_txt(s.str(), label) : read_benchmark_txt(s.str(), label)};
}

}  // namespace bikestab::files
