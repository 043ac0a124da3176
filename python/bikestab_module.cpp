// The Python module `bikestab` (docs/PYTHON.md): one more front end of the input boundary
// (core/input.h) and of the analysis pipeline (core/pipeline.h), like the CLI and the API.
//
// A Python argument becomes the JSON value the API would be sent (a dict, a list, a number, a
// string; a ufloat by its nominal value, a numpy scalar or array by its values) and is read by
// core's readers under the field name the API gives it ("bicycle", "model", "speed",
// "speeds"), so a broken rule raises InputError with the fields and messages of the API's
// problem document (core/error_report.h). The analyses run with the GIL released.
#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/conversion.h"
#include "core/design_key.h"
#include "core/error_report.h"
#include "core/input.h"
#include "core/pipeline.h"
#include "core/presets.h"
#include "studies/runner.h"
#include "studies/spec.h"

namespace py = pybind11;
using nlohmann::json;

namespace bikestab::python {
namespace {

// bikestab.InputError, created when the module is initialised (never freed: the module is never
// unloaded).
PyObject* g_input_error = nullptr;

// ---- JSON <-> Python ----

py::object to_python(const json& j) {
  switch (j.type()) {
    case json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case json::value_t::number_float:
      return py::float_(j.get<double>());
    case json::value_t::string:
      return py::str(j.get_ref<const std::string&>());
    case json::value_t::array: {
      py::list list;
      for (const auto& x : j) list.append(to_python(x));
      return list;
    }
    case json::value_t::object: {
      py::dict dict;
      for (const auto& [key, value] : j.items()) dict[py::str(key)] = to_python(value);
      return dict;
    }
    default:  // null (binary and discarded values are never produced)
      return py::none();
  }
}

[[noreturn]] void not_json(py::handle h, const std::string& path, const std::string& rule) {
  throw ValidationError({{path.empty() ? "body" : path, py::repr(h).cast<std::string>(), rule}});
}

// A Python value as the JSON value it stands for; what has none raises InputError on `path`.
json from_python(py::handle h, const std::string& path) {
  if (h.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(h)) return h.cast<bool>();
  if (py::isinstance<py::str>(h)) return h.cast<std::string>();
  if (py::isinstance<py::float_>(h)) return h.cast<double>();  // numpy.float64 too
  if (py::isinstance<py::dict>(h)) {
    json obj = json::object();
    for (const auto& [key, value] : h.cast<py::dict>()) {
      if (!py::isinstance<py::str>(key)) not_json(key, path, "must be a string (the key of a JSON object)");
      const auto name = key.cast<std::string>();
      obj[name] = from_python(value, field_path(path, name));
    }
    return obj;
  }
  if (py::isinstance<py::list>(h) || py::isinstance<py::tuple>(h) || py::isinstance<py::array>(h)) {
    if (py::isinstance<py::array>(h) && h.attr("ndim").cast<int>() == 0) return from_python(h.attr("item")(), path);
    json list = json::array();
    std::size_t i = 0;
    for (const auto item : h) list.push_back(from_python(item, field_index(path, i++)));
    return list;
  }
  // An uncertainties.ufloat (BicycleParameters' values) by its nominal value.
  if (py::hasattr(h, "nominal_value")) return from_python(h.attr("nominal_value"), path);
  if (PyIndex_Check(h.ptr()) != 0) {  // int, numpy integers
    const auto i = py::reinterpret_steal<py::int_>(PyNumber_Index(h.ptr()));
    long long x = PyLong_AsLongLong(i.ptr());
    if (x == -1 && PyErr_Occurred() != nullptr) {
      PyErr_Clear();
      const double d = PyLong_AsDouble(i.ptr());
      if (d == -1.0 && PyErr_Occurred() != nullptr) {
        PyErr_Clear();
        not_json(h, path, "must be a finite number (this one overflows a double)");
      }
      return d;
    }
    return x;
  }
  if (py::hasattr(h, "__float__")) {  // numpy.float32 and the like
    const double x = PyFloat_AsDouble(h.ptr());
    if (x == -1.0 && PyErr_Occurred() != nullptr) throw py::error_already_set();
    return x;
  }
  not_json(h, path, "must be a JSON value: a dict, a list, a str, a number, a bool or None");
}

// ---- The design ----

// `bicycle`: a preset name, the JSON text of a bicycle, or a dict in any JSON form of a bicycle
// (core/input.h), the 26 benchmark numbers alone being BicycleParameters' parameter dict.
std::optional<Bicycle> read_bicycle_arg(py::handle bicycle, FieldErrors& errors) {
  const std::string path = "bicycle";
  if (!py::isinstance<py::str>(bicycle)) return read_bicycle(from_python(bicycle, path), path, errors);
  const auto text = bicycle.cast<std::string>();
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || text[first] != '{') return read_preset_name(text, path, errors);
  // The parser names fields from the root of the text, which is the field "bicycle" here.
  // (MalformedInput, text that is not JSON, propagates: its detail gives the byte offset in the text.)
  json j;
  try {
    j = parse_json_text(text);
  } catch (const ValidationError& e) {
    for (const auto& err : e.errors())
      errors.add(err.field == "body" ? path : path + "." + err.field, err.value, err.message);
    return std::nullopt;
  }
  return read_bicycle(j, path, errors);
}

// The bicycle and the model, their errors added to `errors` (reported with those of the other
// arguments, as the API reports every broken field of a body at once).
std::optional<Design> read_design(py::handle bicycle, py::handle model, FieldErrors& errors) {
  auto bike = read_bicycle_arg(bicycle, errors);
  std::optional<Model> m;
  bool model_ok = true;
  if (!model.is_none()) {
    m = read_model(from_python(model, "model"), "model", errors);
    model_ok = m.has_value();
  }
  if (!bike || !model_ok) return std::nullopt;
  return make_design(std::move(*bike), m);
}

Design read_design(py::handle bicycle, py::handle model) {
  FieldErrors errors;
  auto d = read_design(bicycle, model, errors);
  errors.throw_if_any();
  return std::move(*d);
}

// The speeds of an array, when every one passes core's check_speed and their number is within
// read_speeds' bounds: the common case, read without naming each element's field
// ("speeds[i]", a string per speed, most of the reading's cost).
std::optional<std::vector<double>> plain_speeds(const double* v, std::size_t n) {
  if (n == 0 || n > limits::kMaxSweepSpeeds) return std::nullopt;
  static const std::string unnamed;
  FieldErrors unused;
  for (std::size_t i = 0; i < n; ++i)
    if (!check_speed(v[i], unnamed, unused)) return std::nullopt;
  return std::vector<double>(v, v + n);
}

// `speeds`: a 1-D array-like of floats, or {"from": a, "to": b, "step": s}; read by core's
// read_speeds as the JSON list (or object) would be, so a broken rule has the API's fields and
// messages.
std::optional<std::vector<double>> read_speeds_arg(py::handle speeds, FieldErrors& errors) {
  json j;
  if (py::isinstance<py::dict>(speeds)) {
    j = from_python(speeds, "speeds");
  } else {
    using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
    const Array a = py::isinstance<py::str>(speeds) ? Array() : Array::ensure(speeds);
    if (!a || a.ndim() != 1) {
      errors.add("speeds", py::repr(speeds).cast<std::string>().substr(0, 200),
                 "must be a 1-D array-like of speeds [m/s] or {\"from\": a, \"to\": b, \"step\": s}");
      return std::nullopt;
    }
    const auto n = static_cast<std::size_t>(a.size());
    if (auto plain = plain_speeds(a.data(), n)) return plain;
    j = json::array();
    j.get_ref<json::array_t&>().reserve(n);
    for (std::size_t i = 0; i < n; ++i) j.push_back(a.data()[i]);
  }
  return read_speeds(j, "speeds", errors);
}

// ---- Results ----

StructureMemo& memo() {
  static StructureMemo m;
  return m;
}

py::object optional_speed(const std::optional<double>& x) {
  return x ? py::object(py::float_(*x)) : py::object(py::none());
}

// The parameter names as Python strings, made once (never freed, like the module).
const std::array<PyObject*, Params::kCount>& param_names() {
  static const auto names = [] {
    std::array<PyObject*, Params::kCount> n{};
    for (std::size_t i = 0; i < n.size(); ++i) n[i] = py::str(std::string(kParamNames[i])).release().ptr();
    return n;
  }();
  return names;
}

py::object gradient(const std::optional<Gradient>& g) {
  if (!g) return py::none();
  py::dict d;
  for (std::size_t i = 0; i < Params::kCount; ++i) d[py::handle(param_names()[i])] = (*g)[i] + 0.0;
  return d;
}

void tag(py::dict& d, const Design& design) {
  const ResultTags t = tags_of(design);
  d["model"] = std::string(t.model);
  d["parametrisation"] = std::string(t.parametrisation);
}

py::list presets_list() {
  py::list out;
  for (const auto& p : presets()) {
    py::dict d;
    d["name"] = p.name;
    d["description"] = p.description;
    d["parametrisation"] = std::string(parametrisation_name(p.bicycle.parametrisation()));
    out.append(d);
  }
  return out;
}

// The eigenvalues at one speed, and the design they are of.
std::pair<Design, EigenResult> eigen_at_speed(py::handle bicycle, py::handle speed, py::handle model) {
  FieldErrors errors;
  auto d = read_design(bicycle, model, errors);
  const auto v = read_speed(from_python(speed, "speed"), "speed", errors);
  errors.throw_if_any();
  py::gil_scoped_release unlocked;
  Workspace ws{nullptr, &memo(), {}};
  EigenResult r = analyse_eigenvalues(*d, *v, ws);
  return {std::move(*d), r};
}

py::array_t<std::complex<double>> eig(py::handle bicycle, py::handle speed, py::handle model) {
  const EigenResult r = eigen_at_speed(bicycle, speed, model).second;
  py::array_t<std::complex<double>> out(4);
  for (std::size_t i = 0; i < 4; ++i) out.mutable_at(i) = r.modes[i].s;
  return out;
}

py::dict modes(py::handle bicycle, py::handle speed, py::handle model) {
  const auto [d, r] = eigen_at_speed(bicycle, speed, model);
  py::array_t<std::complex<double>> values(4);
  py::array_t<std::complex<double>> vectors({4, 2});
  py::list labels;
  for (std::size_t i = 0; i < 4; ++i) {
    values.mutable_at(i) = r.modes[i].s;
    vectors.mutable_at(i, 0) = r.modes[i].lean;
    vectors.mutable_at(i, 1) = r.modes[i].steer;
    labels.append(std::string(mode_name(r.modes[i].mode)));
  }
  py::dict out;
  out["speed"] = r.speed;
  out["stable"] = r.stable;
  out["labels"] = labels;
  out["eigenvalues"] = values;
  out["eigenvectors"] = vectors;
  tag(out, d);
  return out;
}

py::dict sweep(py::handle bicycle, py::handle speeds, py::handle model) {
  FieldErrors errors;
  const auto d = read_design(bicycle, model, errors);
  const auto v = read_speeds_arg(speeds, errors);
  errors.throw_if_any();
  Sweep s;
  {
    py::gil_scoped_release unlocked;
    Workspace ws{nullptr, &memo(), {}};
    s = analyse_sweep(*d, *v, ws);
  }
  const auto n = static_cast<py::ssize_t>(s.speeds.size());
  const auto k = static_cast<py::ssize_t>(s.curves.size());
  py::array_t<double> speed_out(n);
  py::array_t<std::complex<double>> values({n, k});
  py::array_t<bool> stable(n);
  py::list labels;
  auto sp = speed_out.mutable_unchecked<1>();
  auto ev = values.mutable_unchecked<2>();
  auto st = stable.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    sp(i) = s.speeds[static_cast<std::size_t>(i)];
    st(i) = s.stable[static_cast<std::size_t>(i)];
  }
  for (py::ssize_t c = 0; c < k; ++c) {
    const ModeCurve& curve = s.curves[static_cast<std::size_t>(c)];
    labels.append(std::string(mode_name(curve.mode)) + (curve.branch ? std::to_string(curve.branch + 1) : ""));
    for (py::ssize_t i = 0; i < n; ++i)
      ev(i, c) = {curve.re[static_cast<std::size_t>(i)], curve.im[static_cast<std::size_t>(i)]};
  }
  py::dict out;
  out["speeds"] = speed_out;
  out["eigenvalues"] = values;
  out["labels"] = labels;
  out["stable"] = stable;
  tag(out, *d);
  return out;
}

py::dict band(py::handle bicycle, py::handle model) {
  const Design d = read_design(bicycle, model);
  BandResult r;
  {
    py::gil_scoped_release unlocked;
    Workspace ws{nullptr, &memo(), {}};
    r = analyse_band(d, ws);
  }
  const Band& b = r.band;
  py::list intervals, crossings;
  for (const auto& iv : b.stable_intervals) intervals.append(py::make_tuple(iv.lo, optional_speed(iv.hi)));
  for (const auto& c : b.crossings) {
    py::dict x;
    x["speed"] = c.speed;
    x["mode"] = std::string(mode_name(c.mode));
    x["becomes"] = c.becomes_stable ? "stable" : "unstable";
    x["condition"] = c.condition == Condition::hurwitz ? "hurwitz" : "det_K";
    crossings.append(x);
  }
  py::dict out;
  out["weave_speed"] = optional_speed(b.weave_speed);
  out["capsize_speed"] = optional_speed(b.capsize_speed);
  out["weave_birth_speed"] = optional_speed(b.weave_birth_speed);
  out["stable_intervals"] = intervals;
  out["crossings"] = crossings;
  out["description"] = describe(b);
  if (r.sensitivities) {
    py::dict s;
    s["weave_speed"] = gradient(r.sensitivities->weave_speed);
    s["capsize_speed"] = gradient(r.sensitivities->capsize_speed);
    out["sensitivities"] = s;
  } else {
    out["sensitivities"] = py::none();
  }
  tag(out, d);
  return out;
}

py::array_t<double> matrix(const Mat2<double>& A) {
  py::array_t<double> out({2, 2});
  for (py::ssize_t i = 0; i < 2; ++i)
    for (py::ssize_t j = 0; j < 2; ++j) out.mutable_at(i, j) = A(i, j);
  return out;
}

py::dict matrices(py::handle bicycle, py::handle model) {
  const Design d = read_design(bicycle, model);
  Canonical m;
  {
    py::gil_scoped_release unlocked;
    Workspace ws;
    m = linearise(d, ws);
  }
  py::dict out;
  out["M"] = matrix(m.M);
  out["C1"] = matrix(m.C1);
  out["K0"] = matrix(m.K0);
  out["K2"] = matrix(m.K2);
  out["g"] = m.g;
  tag(out, d);
  return out;
}

py::object convert(py::handle bicycle) {
  FieldErrors errors;
  auto bike = read_bicycle_arg(bicycle, errors);
  errors.throw_if_any();
  return to_python(to_json(convert_to_benchmark(*bike)));
}

// A study spec (studies/spec.h) run in this process without a cache, as `bikestab study run`
// would run it; Ctrl-C cancels it between two evaluations (KeyboardInterrupt).
py::object study(py::handle spec) {
  json j;
  if (py::isinstance<py::str>(spec)) {
    j = parse_json_text(spec.cast<std::string>());
  } else {
    j = from_python(spec, "");
  }
  const studies::StudySpec s = studies::parse_study_spec(j);
  bool interrupted = false;
  studies::StudyOptions o;
  o.cancelled = [&] {
    py::gil_scoped_acquire locked;
    interrupted = interrupted || PyErr_CheckSignals() != 0;
    return interrupted;
  };
  studies::StudySummary summary;
  {
    py::gil_scoped_release unlocked;
    summary = studies::run_study(s, o);
  }
  if (interrupted) throw py::error_already_set();
  return to_python(studies::result_to_json(s, summary));
}

// ---- Errors ----

void raise_input_error(const std::string& detail, const json& errors, int status, const char* type) {
  const py::handle cls(g_input_error);
  const py::object e = cls(detail, to_python(errors), status, type);
  PyErr_SetObject(g_input_error, e.ptr());
}

// pybind11 calls it with the exception by value (its ExceptionTranslator type).
void translate(std::exception_ptr p) {  // NOLINT(performance-unnecessary-value-param)
  try {
    if (p) std::rethrow_exception(p);
  } catch (const ValidationError& e) {
    raise_input_error(errors_detail(e.errors()), errors_json(e.errors()), 422, "/problems/invalid-input");
  } catch (const MalformedInput& e) {
    raise_input_error(e.what(), json::array(), 400, "/problems/malformed-json");
  }
}

constexpr const char* kInputErrorSource = R"(
class InputError(ValueError):
    """Input that breaks a rule of the input boundary: the API's problem document as an exception.

    ``errors`` is the list of broken rules, dicts ``{"field", "value", "message"}`` with exactly
    the fields and messages the HTTP API answers (``bicycle.overrides.zB``, ``speeds[3]``,
    ``model``); ``detail`` is the document's one-line detail (also ``str(e)``), ``status`` its
    HTTP status (422: invalid input; 400: malformed JSON text, with no ``errors``) and ``type``
    its type (``/problems/invalid-input``, ``/problems/malformed-json``).
    """

    def __init__(self, detail, errors=(), status=422, type="/problems/invalid-input"):
        super().__init__(detail)
        self.detail = detail
        self.errors = list(errors)
        self.status = status
        self.type = type
)";

}  // namespace
}  // namespace bikestab::python

PYBIND11_MODULE(bikestab, m) {
  using namespace bikestab::python;
  namespace bs = bikestab;
  m.doc() =
      "bikestab: self-stability of bicycles (the linearised Whipple model of Meijaard et al. 2007).\n\n"
      "A BICYCLE is a preset name ('benchmark', presets()), the JSON text of a bicycle as the HTTP API takes it,\n"
      "or a dict in any of those forms ({'preset': 'benchmark', 'overrides': {'c': 0.1}}, {'parameters': {...}},\n"
      "or the 26 benchmark parameters alone, e.g. BicycleParameters' parameter dict, ufloats taken at their\n"
      "nominal value). MODEL is 'closed-form' or 'multibody' (None: the bicycle's default). Results are in\n"
      "the benchmark convention: q = [lean phi, steer delta], x forward, z down. A broken rule raises\n"
      "InputError (a ValueError) with the fields and messages of the API's problem documents.";
  m.attr("__version__") = std::string(bs::engine_version());

  py::dict scope = m.attr("__dict__");
  py::exec(kInputErrorSource, scope);
  g_input_error = py::object(m.attr("InputError")).release().ptr();
  py::register_exception_translator(&translate);

  m.def("presets", &presets_list,
        "presets() -> list of dict\n\nThe bicycles shipped with bikestab: [{'name', 'description', "
        "'parametrisation'}], sorted by name (as `bikestab presets --json`).");
  m.def("eig", &eig, py::arg("bicycle"), py::arg("speed"), py::arg("model") = py::none(),
        "eig(bicycle, speed, model=None) -> numpy.ndarray (4,) complex\n\n"
        "The four eigenvalues [1/s] at forward speed `speed` [m/s], ordered by mode (weave, capsize, castor, ...),\n"
        "then imaginary part descending: the order of `bikestab eig --json`. modes() gives their labels.");
  m.def("modes", &modes, py::arg("bicycle"), py::arg("speed"), py::arg("model") = py::none(),
        "modes(bicycle, speed, model=None) -> dict\n\n"
        "The eigenvalues at one speed with their modes: {'speed', 'stable', 'labels' (4 str), 'eigenvalues'\n"
        "(4,) complex, 'eigenvectors' (4, 2) complex [lean, steer] (larger component 1), 'model',\n"
        "'parametrisation'}.");
  m.def("sweep", &sweep, py::arg("bicycle"), py::arg("speeds"), py::arg("model") = py::none(),
        "sweep(bicycle, speeds, model=None) -> dict\n\n"
        "Eigenvalues over speeds: `speeds` is any 1-D array-like of float [m/s] (at most 20,000) or\n"
        "{'from': a, 'to': b, 'step': s}. Returns {'speeds' (n,) float, 'eigenvalues' (n, k) complex (one\n"
        "column per mode curve, NaN where that mode does not exist), 'labels' (k str: 'weave', 'weave2',\n"
        "'capsize', 'castor', the columns of `bikestab sweep`), 'stable' (n,) bool, 'model', 'parametrisation'}.\n"
        "Labels follow each eigenvalue continuously over speed.");
  m.def("band", &band, py::arg("bicycle"), py::arg("model") = py::none(),
        "band(bicycle, model=None) -> dict\n\n"
        "The exact self-stable speed band (Routh-Hurwitz; no grid): {'weave_speed', 'capsize_speed',\n"
        "'weave_birth_speed' (float or None, m/s), 'stable_intervals' [(lo, hi or None)], 'crossings'\n"
        "[{'speed', 'mode', 'becomes', 'condition'}], 'description', 'sensitivities' ({'weave_speed',\n"
        "'capsize_speed'}: {parameter: d(speed)/d(parameter)} or None; None for a sevilla bicycle),\n"
        "'model', 'parametrisation'}.");
  m.def("matrices", &matrices, py::arg("bicycle"), py::arg("model") = py::none(),
        "matrices(bicycle, model=None) -> dict\n\n"
        "The linearised equations M q'' + v C1 q' + (g K0 + v^2 K2) q = f: {'M', 'C1', 'K0', 'K2' (2, 2)\n"
        "float arrays, 'g', 'model', 'parametrisation'}.");
  m.def("convert", &convert, py::arg("bicycle"),
        "convert(bicycle) -> dict\n\n"
        "The bicycle as the 26 benchmark parameters (as `bikestab convert --to benchmark --json`): {'name',\n"
        "'parametrisation': 'benchmark', 'description', 'parameters'}, itself a bicycle for the other functions.");
  m.def("study", &study, py::arg("spec"),
        "study(spec) -> dict\n\n"
        "Runs a design study (a dict or the JSON text of a spec, docs/STUDIES.md: the spec of `bikestab study\n"
        "run`) in this process, without a cache, and returns its result document (the `result` of `bikestab\n"
        "study show --json`). Ctrl-C stops it between two evaluations (KeyboardInterrupt).");
}
