"""The Python module against three independent references: the built CLI (`bikestab ... --json`,
the same numbers to the last digit: floats compared with ==), the HTTP API's problem documents
(the same fields and messages, from a real `bikestab serve`), and the published benchmark values
(tests/data/meijaard2007.json, to the "published" tier of docs/notation.md: 1e-12 absolute
against the 40-digit values)."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from uncertainties import ufloat

import bikestab
from conftest import BINARY, SOURCE_DIR, cli_json

REFERENCE = json.loads((SOURCE_DIR / "tests/data/meijaard2007.json").read_text())
PUBLISHED = 1e-12  # docs/notation.md, "published" tier
BENCHMARK = REFERENCE["parameters"]
# Benchmark-parametrised presets and a sevilla one (its default model is the multibody model).
BIKES = ["benchmark", "yellowrev", "stratos", "browser", "sevilla-thesis"]


def same(a, b):
    """Equal to the last digit; NaN (a mode that does not exist) matches the API's null."""
    if b is None:
        return math.isnan(a)
    return a == b


# ---- presets ----

def test_presets_are_the_cli_presets():
    assert bikestab.presets() == cli_json("presets")
    assert "benchmark" in [p["name"] for p in bikestab.presets()]


# ---- every design form gives the same design ----

def benchmark_forms():
    text = json.dumps({"parameters": BENCHMARK})
    return {
        "preset name": "benchmark",
        "preset dict": {"preset": "benchmark"},
        "JSON text": text,
        "JSON text with blanks": "  \n" + json.dumps({"preset": "benchmark"}),
        "parameters dict": {"parameters": BENCHMARK},
        "26 numbers": dict(BENCHMARK),
        "BicycleParameters ufloats": {k: ufloat(v, 0.01 * abs(v)) for k, v in BENCHMARK.items()},
        "numpy scalars": {k: np.float64(v) for k, v in BENCHMARK.items()},
        "converted": bikestab.convert("benchmark"),
    }


@pytest.mark.parametrize("form", list(benchmark_forms()))
def test_every_design_form_is_the_benchmark(form):
    m = bikestab.matrices(benchmark_forms()[form])
    ref = bikestab.matrices("benchmark")
    for k in ("M", "C1", "K0", "K2"):
        assert np.array_equal(m[k], ref[k]), k
    assert m["g"] == ref["g"] == 9.81
    assert (m["model"], m["parametrisation"]) == ("closed-form", "benchmark")


def test_overrides_change_the_design(tmp_path):
    bike = {"preset": "benchmark", "overrides": {"c": 0.1}}
    (tmp_path / "bike.json").write_text(json.dumps(bike))
    changed = bikestab.band(bike)["weave_speed"]
    assert changed == cli_json("band", "--bike", str(tmp_path / "bike.json"))["weave_speed"]
    assert changed != bikestab.band("benchmark")["weave_speed"]


# ---- numpy: types and shapes ----

def test_numpy_shapes_and_types():
    ev = bikestab.eig("benchmark", 5)
    assert isinstance(ev, np.ndarray) and ev.dtype == np.complex128 and ev.shape == (4,)
    s = bikestab.sweep("benchmark", np.linspace(0, 10, 101))
    assert s["speeds"].dtype == np.float64 and s["speeds"].shape == (101,)
    assert s["eigenvalues"].dtype == np.complex128 and s["eigenvalues"].shape == (101, 4)
    assert s["stable"].dtype == np.bool_ and s["stable"].shape == (101,)
    assert s["labels"] == ["weave", "weave2", "capsize", "castor"]
    for k in ("M", "C1", "K0", "K2"):
        a = bikestab.matrices("benchmark")[k]
        assert a.dtype == np.float64 and a.shape == (2, 2)
    md = bikestab.modes("benchmark", 5)
    assert md["eigenvalues"].shape == (4,) and md["eigenvectors"].shape == (4, 2)
    assert md["labels"] == ["weave", "weave", "capsize", "castor"]


@pytest.mark.parametrize("speeds", [
    [0.0, 2.5, 5.0], (0, 2.5, 5), np.array([0, 2.5, 5], dtype=np.float32), np.array([0, 2.5, 5], dtype=np.int64),
    range(0, 6, 5)])
def test_sweep_takes_any_1d_array_like(speeds):
    s = bikestab.sweep("benchmark", speeds)
    expected = np.asarray(speeds, dtype=float)
    assert np.array_equal(s["speeds"], expected)
    for i, v in enumerate(expected):
        assert np.array_equal(np.sort_complex(s["eigenvalues"][i]), np.sort_complex(bikestab.eig("benchmark", v)))


# ---- the same numbers as the CLI, to the last digit ----

@pytest.mark.parametrize("bike", BIKES)
def test_eig_is_the_cli(bike):
    for v in (0.0, 1.5, 5.0, 12.25):
        cli = cli_json("eig", "--bike", bike, "--speed", repr(v))
        ev = bikestab.eig(bike, v)
        md = bikestab.modes(bike, v)
        assert md["stable"] == cli["stable"] and md["speed"] == cli["speed"]
        for i, e in enumerate(cli["eigenvalues"]):
            assert (ev[i].real, ev[i].imag) == (e["re"], e["im"])
            assert md["labels"][i] == e["mode"]
            for j, part in enumerate(("lean", "steer")):
                z = md["eigenvectors"][i, j]
                assert (z.real + 0.0, z.imag + 0.0) == (e["eigenvector"][part]["re"], e["eigenvector"][part]["im"])


@pytest.mark.parametrize("bike", BIKES)
def test_sweep_is_the_cli(bike):
    cli = cli_json("sweep", "--bike", bike, "--from", "0", "--to", "10", "--step", "0.05")
    for speeds in ({"from": 0, "to": 10, "step": 0.05}, np.array(cli["speeds"])):
        s = bikestab.sweep(bike, speeds)
        assert s["speeds"].tolist() == cli["speeds"]
        assert s["stable"].tolist() == cli["stable"]
        assert len(s["labels"]) == len(cli["modes"])
        for c, curve in enumerate(cli["modes"]):
            assert s["labels"][c] == curve["mode"] + (str(curve["branch"] + 1) if curve["branch"] else "")
            col = s["eigenvalues"][:, c]
            assert all(same(z.real, re) and same(z.imag, im) for z, re, im in zip(col, curve["re"], curve["im"]))


@pytest.mark.parametrize("bike", BIKES)
@pytest.mark.parametrize("model", [None, "multibody"])
def test_band_is_the_cli(bike, model):
    args = ["band", "--bike", bike] + (["--model", model] if model else [])
    cli = cli_json(*args)
    b = bikestab.band(bike, model=model)
    for k in ("weave_speed", "capsize_speed", "weave_birth_speed", "description", "model", "parametrisation"):
        assert b[k] == cli[k], k
    assert [list(iv) for iv in b["stable_intervals"]] == cli["stable_intervals"]
    assert b["crossings"] == cli["crossings"]
    if cli.get("sensitivities") is None:
        assert b["sensitivities"] is None
    else:
        for k in ("weave_speed", "capsize_speed"):
            assert b["sensitivities"][k] == cli["sensitivities"][k], k


@pytest.mark.parametrize("bike", BIKES)
@pytest.mark.parametrize("model", [None, "closed-form", "multibody"])
def test_matrices_are_the_cli(bike, model):
    args = ["matrices", "--bike", bike] + (["--model", model] if model else [])
    cli = cli_json(*args)
    m = bikestab.matrices(bike, model)
    for k in ("M", "C1", "K0", "K2"):
        assert m[k].tolist() == cli[k], k
    assert (m["g"], m["model"], m["parametrisation"]) == (cli["g"], cli["model"], cli["parametrisation"])


@pytest.mark.parametrize("bike", ["benchmark", "sevilla-thesis"])
def test_convert_is_the_cli(bike):
    converted = bikestab.convert(bike)
    assert converted == cli_json("convert", "--bike", bike, "--to", "benchmark")
    # The conversion is itself a bicycle, with the matrices of the original to round-off (the
    # "two algorithms" tier, 1e-9 relative, docs/notation.md).
    a, b = bikestab.matrices(converted, "closed-form"), bikestab.matrices(bike, "multibody")
    for k in ("M", "C1", "K0", "K2"):
        assert np.allclose(a[k], b[k], rtol=1e-9, atol=1e-9 * np.abs(b[k]).max()), k


# ---- the published benchmark ----

def test_eigenvalues_at_the_published_speeds():
    for row in REFERENCE["eigenvalues_table2"]:
        v, ref = row["v"], row["digits40"]
        ev = bikestab.eig(REFERENCE["parameters"], v)
        if "real_eigenvalues" in ref:
            assert np.all(ev.imag == 0)
            assert np.allclose(np.sort(ev.real), [float(x) for x in ref["real_eigenvalues"]], rtol=0, atol=PUBLISHED)
            continue
        labels = bikestab.modes(REFERENCE["parameters"], v)["labels"]
        by_mode = {"castor": float(ref["caster"]), "capsize": float(ref["capsize"])}
        for z, label in zip(ev, labels):
            if label == "weave":
                assert abs(z.real - float(ref["weave"][0])) <= PUBLISHED, v
                assert abs(abs(z.imag) - float(ref["weave"][1])) <= PUBLISHED, v
            else:
                assert abs(z.real - by_mode[label]) <= PUBLISHED and z.imag == 0, (v, label)


def test_critical_speeds_are_published():
    crit = REFERENCE["critical_speeds"]
    b = bikestab.band(REFERENCE["parameters"])
    assert abs(b["weave_speed"] - float(crit["weave_speed"]["digits40"])) <= PUBLISHED
    assert abs(b["capsize_speed"] - float(crit["capsize_speed"]["digits40"])) <= PUBLISHED
    assert abs(b["weave_birth_speed"] - float(crit["weave_pair_birth_speed_v_d"]["digits40"])) <= PUBLISHED
    lo, hi = b["stable_intervals"][0]
    assert (lo, hi) == (b["weave_speed"], b["capsize_speed"])


# ---- errors: the API's problem documents ----

@pytest.mark.parametrize("route,body,call", [
    ("eigenvalues", {"bicycle": {"preset": "benchmark", "overrides": {"zB": 0.2}}, "speed": 5},
     lambda: bikestab.eig({"preset": "benchmark", "overrides": {"zB": 0.2}}, 5)),
    ("eigenvalues", {"bicycle": {"preset": "nosuch"}, "speed": -1, "model": "fancy"},
     lambda: bikestab.eig({"preset": "nosuch"}, -1, model="fancy")),
    ("eigenvalues", {"bicycle": {"preset": "benchmark"}, "speed": 5, "model": 3},
     lambda: bikestab.modes("benchmark", 5, model=3)),
    ("sweep", {"bicycle": {"preset": "benchmark"}, "speeds": [1, -2, 200]},
     lambda: bikestab.sweep("benchmark", np.array([1, -2, 200]))),
    ("sweep", {"bicycle": {"preset": "benchmark"}, "speeds": {"from": 0, "to": 1e6, "step": 1e-3}},
     lambda: bikestab.sweep("benchmark", {"from": 0, "to": 1e6, "step": 1e-3})),
    ("sweep", {"bicycle": {"preset": "benchmark"}, "speeds": []}, lambda: bikestab.sweep("benchmark", [])),
    ("sweep", {"bicycle": {"preset": "benchmark"}, "speeds": [1.0] * 20_001},
     lambda: bikestab.sweep("benchmark", np.ones(20_001))),
    ("band", {"bicycle": {"parameters": {**BENCHMARK, "mB": -1, "c": "x"}}},
     lambda: bikestab.band({"parameters": {**BENCHMARK, "mB": -1, "c": "x"}})),
    ("band", {"bicycle": {k: v for k, v in BENCHMARK.items() if k != "w"}},
     lambda: bikestab.band({k: ufloat(v, 0) for k, v in BENCHMARK.items() if k != "w"})),
    ("band", {"bicycle": 42}, lambda: bikestab.band(42)),
    ("matrices", {"bicycle": {"preset": "benchmark", "overrides": {"rR": 0}}, "model": "multibody"},
     lambda: bikestab.matrices('{"preset": "benchmark", "overrides": {"rR": 0}}', "multibody")),
    ("band", '{"bicycle": {"preset": "benchmark", "overrides": {"c": NaN}}}',
     lambda: bikestab.band('{"preset": "benchmark", "overrides": {"c": NaN}}')),
])
def test_errors_are_the_api_problem(api, route, body, call):
    status, problem = api.post(route, body)
    with pytest.raises(bikestab.InputError) as info:
        call()
    e = info.value
    assert isinstance(e, ValueError)
    assert (e.status, e.type, e.detail, e.errors) == (status, problem["type"], problem["detail"], problem["errors"])
    assert str(e) == problem["detail"]
    assert status == 422 and e.errors


def test_malformed_json_text(api):
    status, problem = api.post("band", '{"bicycle": {"preset": }}')
    with pytest.raises(bikestab.InputError) as info:
        bikestab.band('{"preset": }')
    e = info.value
    assert (e.status, e.type, e.errors) == (status, problem["type"], []) == (400, "/problems/malformed-json", [])
    # The parser's detail, with the byte and field in the text given (the API's counts in its body).
    assert e.detail == ("not valid JSON (byte 12, in field 'preset'): parse error at line 1, column 12: syntax error "
                        "while parsing value - unexpected '}'; expected '[', '{', or a literal")
    assert problem["detail"] == e.detail.replace("12", "24").replace("'preset'", "'bicycle.preset'")


def test_unknown_preset_name_and_values_that_are_not_json():
    with pytest.raises(bikestab.InputError) as info:
        bikestab.band("nosuch")
    assert [x["field"] for x in info.value.errors] == ["bicycle"]
    with pytest.raises(bikestab.InputError) as info:
        bikestab.band({"preset": "benchmark", "overrides": {"c": object()}})
    assert [x["field"] for x in info.value.errors] == ["bicycle.overrides.c"]
    assert info.value.errors[0]["message"].startswith("must be a JSON value")
    with pytest.raises(bikestab.InputError) as info:
        bikestab.sweep("benchmark", np.zeros((2, 2)))
    assert [x["field"] for x in info.value.errors] == ["speeds"]


# ---- study ----

def test_study_is_the_cli(tmp_path):
    spec = {"kind": "sweep", "name": "python", "base": {"preset": "benchmark"},
            "sweep": {"axes": [{"parameter": "c", "from": 0.02, "to": 0.12, "steps": 6},
                               {"parameter": "lam", "values": [0.2, 0.3]}]}}
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    out = subprocess.run([BINARY, "study", "run", str(tmp_path / "spec.json"), "--db", str(tmp_path / "db"), "--json"],
                         check=True, capture_output=True, text=True, timeout=120)
    cli = json.loads(out.stdout)
    cli = cli.get("result", cli)
    mine = bikestab.study(spec)
    assert mine == bikestab.study(json.dumps(spec))
    # "statistics" says what the cache held (none here); everything else is a function of the spec.
    mine.pop("statistics"), cli.pop("statistics")
    assert mine == cli
    assert len(mine["points"]) == 12


def test_study_errors_name_the_spec_field():
    with pytest.raises(bikestab.InputError) as info:
        bikestab.study({"kind": "sweep", "base": {"preset": "benchmark"},
                        "sweep": {"axes": [{"parameter": "nosuch", "values": [1]}]}})
    assert [x["field"] for x in info.value.errors] == ["sweep.axes[0].parameter"]


# ---- the example ----

def test_plot_bands_example_writes_a_png(tmp_path):
    out = tmp_path / "bands.png"
    subprocess.run([sys.executable, str(SOURCE_DIR / "examples/plot_bands.py"), "--out", str(out)], check=True,
                   timeout=120)
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


# ---- the type stub ----

def test_stub_declares_every_public_name():
    import ast
    stub = ast.parse((SOURCE_DIR / "python/bikestab.pyi").read_text())
    declared = {n.name for n in stub.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    public = {k for k, v in vars(bikestab).items() if not k.startswith("_") and callable(v)}
    assert public <= declared, public - declared
    assert {n for n in declared if n[0].islower()} == {n for n in public if n[0].islower()}
    assert all(getattr(bikestab, name).__doc__ for name in public)
