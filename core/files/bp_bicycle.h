// The bicycle files of BicycleParameters (moorepants/BicycleParameters), docs/BICYCLEPARAMETERS.md:
//
//   <Name>Benchmark.txt  the 26 benchmark parameters, `name = value+/-std`
//   <Name>Measured.txt   the raw measurements (geometry, masses, hanging angles, pendulum periods)
//                        from which the benchmark parameters are computed by the published method
//                        (Kooijman, Schwab & Meijaard 2008; Moore 2012, "Physical parameters")
//
// Both give the parameters with their standard deviations; the measured computation also gives
// their full covariance (the parameters share measurements: lam enters c, xB, zB, every inertia
// of the frames), by first-order propagation through forward-mode AD of the computation, each
// measured number an independent variable (as the `uncertainties` package the peer uses does).
//
// Errors are FieldErrors naming the file, the line and the rule ("<file>:<line>: <name>").
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/param_uncertainty.h"

namespace bikestab::files {

// Parameters with their standard deviations (0: exact), and the covariance when known (its
// diagonal is std^2; absent: the parameters are taken as independent).
struct Correction {
  std::string name;  // "IByy" or "IHyy"
  double measured = 0, used = 0;
  std::string why;
};
struct UncertainParams {
  Params value;  // as the file gives them, or as the method computes them
  Params std;
  std::optional<ParamCovariance> covariance;
  // `value` with the pitch inertias IByy, IHyy moved into the interval a rigid body allows when a
  // measurement error puts them outside (the principal moments must obey the triangle inequality:
  // BrowserBenchmark.txt's IByy does not). They do not enter the linearised equations about
  // upright straight running, so the matrices, eigenvalues and bands are those of `value`; the
  // presets of core/presets make the same correction. Every other physical rule is an error.
  Params realised;
  std::vector<Correction> corrections;
};

// Moves IByy and IHyy into [l_max - l_min, l_max + l_min] of the principal moments of their x-z
// inertia block, when outside; what was moved.
std::vector<Correction> realise_pitch_inertias(Params& p);

// <Name>Benchmark.txt: each of the 26 names once ("lambda" for "lam" too); also accepted and not
// used: yB, yH (must be 0: the bicycle is laterally symmetric), IRzz, IFzz (must equal IRxx,
// IFxx: wheels are axisymmetric) and the split front frame's parts G and S (mG, xG, zG, IGxx,
// IGyy, IGzz, IGxz and the same for S), which the H numbers already sum. Any other name is an
// error, and so is a value that breaks a physical rule (core/parameters.h check()).
// `apply_rules` false skips the physical rules (and `realised` is `value`): the file's numbers as
// they are, for comparison (TmsBenchmark.txt, the two-mass skate, has frames without inertia,
// which a Whipple bicycle here may not have).
UncertainParams read_benchmark_txt(std::string_view text, const std::string& file, bool apply_rules = true);

// <Name>Measured.txt, computed as in docs/BICYCLEPARAMETERS.md. Throws ValidationError.
UncertainParams read_measured_txt(std::string_view text, const std::string& file);

// A <Name>Benchmark.txt of `p` (with `std` when given), in the order of kParamNames; reading it
// back with read_benchmark_txt gives the same doubles.
std::string write_benchmark_txt(const Params& p, const Params* std = nullptr);

// A BicycleParameters data folder (the one holding bicycles/ and riders/) and a bicycle name:
// bicycles/<Name>/Parameters/<Name>Benchmark.txt when there is one (as the peer does), else
// bicycles/<Name>/RawData/<Name>Measured.txt. `prefer_measured` takes the Measured.txt first.
// A missing folder or bicycle is a ValidationError on `field`.
// The path of the file read_bicycleparameters_folder reads.
std::string bicycleparameters_file(const std::string& folder, const std::string& name, const std::string& field,
                                   bool prefer_measured = false);
struct FolderBicycle {
  std::string file;  // the file read
  UncertainParams params;
};
FolderBicycle read_bicycleparameters_folder(const std::string& folder, const std::string& name,
                                            const std::string& field, bool prefer_measured = false);

}  // namespace bikestab::files
