#!/usr/bin/python3
"""bikestab's Python module against BicycleParameters, in one process, same run (docs/BENCHMARKS.md).

    peers=$(mktemp -d)   # extract ../shared/peers/*.tar.gz as ../shared/peers/README.md says
    for a in ../shared/peers/*.tar.gz; do d=$(basename "$a" .tar.gz); mkdir -p "$peers/$d"; tar -xzf "$a" -C "$peers/$d"; done
    BP_SRC=$peers/bicycleparameters-e061bc9 DTK_SRC=$peers/dynamicisttoolkit-95e401d YEADON_SRC=$peers/yeadon-9740437 \\
      PYTHONPATH=build/release/python /usr/bin/python3 bench/python_vs_bicycleparameters.py

sweep: bikestab.sweep(benchmark, 10,001 speeds) against Meijaard2007Model.calc_eigen(v=speeds).
band:  bikestab.band(benchmark) (exact band and the 52 sensitivities) against BicycleParameters'
       eigenvalues scanned over 0..10 m/s plus brentq at each sign change of max Re: the
       critical_speeds() of ../shared/peers/run_peer.py (which drives the peer; it has no function
       for the weave and capsize speeds), with the 4001 scan points of its `eig` sub-command and
       the 1001 of its `timing` sub-command.
Each figure is the best (and the median) of --repeat runs of a loop of calls; wall clock and
process CPU time. Prints a JSON document.
"""

import argparse
import contextlib
import importlib.util
import json
import os
import pathlib
import statistics
import sys
import time
import warnings

import numpy as np

import bikestab

HERE = pathlib.Path(__file__).resolve().parent


def load_run_peer(path):
    spec = importlib.util.spec_from_file_location("run_peer", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def timed(fn, calls, repeat):
    """Per-call (best, median) wall and CPU seconds over `repeat` loops of `calls` calls."""
    wall, cpu = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        for _ in range(calls):
            fn()
        wall.append((time.perf_counter() - w0) / calls)
        cpu.append((time.process_time() - c0) / calls)
    return {"wall_best_s": min(wall), "wall_median_s": statistics.median(wall),
            "cpu_best_s": min(cpu), "cpu_median_s": statistics.median(cpu), "calls": calls, "repeat": repeat}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--run-peer", default=str(HERE.parent.parent / "shared/peers/run_peer.py"),
                    help="path of run_peer.py (default: ../shared/peers/run_peer.py)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--scan", default="4001,1001", help="scan points of the peer's band search (comma-separated)")
    args = ap.parse_args()

    rp = load_run_peer(args.run_peer)
    peer = rp.import_peer()  # needs BP_SRC
    par = dict(rp.load_params(str(HERE.parent / "tests/data/meijaard2007.json"), "parameters"))
    speeds = np.linspace(0.0, 10.0, 10001)
    model = rp.peer_model(peer, par)

    with warnings.catch_warnings(), contextlib.redirect_stdout(sys.stderr):
        warnings.simplefilter("ignore")
        # Same answers first: the eigenvalues at every speed and the critical speeds.
        ours = bikestab.sweep(par, speeds)["eigenvalues"]
        theirs, _ = model.calc_eigen(v=speeds)
        sweep_diff = float(np.max(np.abs(np.sort(ours, axis=1) - np.sort(theirs, axis=1))))
        band = bikestab.band(par)
        scans = [int(n) for n in args.scan.split(",")]
        speed_diff = 0.0
        for n in scans:
            crit = rp.critical_speeds(peer, par, 0.0, 10.0, n=n)
            speed_diff = max(speed_diff, abs(band["weave_speed"] - crit["weave_speed"]),
                             abs(band["capsize_speed"] - crit["capsize_speed"]))

        sweep_ours = timed(lambda: bikestab.sweep(par, speeds), 20, args.repeat)
        sweep_theirs = timed(lambda: model.calc_eigen(v=speeds), 1, args.repeat)
        band_ours = timed(lambda: bikestab.band(par), 2000, args.repeat)
        band_theirs = {n: timed(lambda n=n: rp.critical_speeds(peer, par, 0.0, 10.0, n=n), 1, args.repeat)
                       for n in scans}

    def ratio(a, b, key):
        return b[key] / a[key]

    out = {
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "bikestab": bikestab.__version__,
        "versions": rp.versions(peer),
        "agreement": {"sweep_max_abs_eigenvalue_difference": sweep_diff,
                      "band_max_abs_critical_speed_difference_m_s": speed_diff},
        "sweep_10001": {"bikestab": sweep_ours, "bicycleparameters_calc_eigen": sweep_theirs,
                        "ratio_wall_best": ratio(sweep_ours, sweep_theirs, "wall_best_s"),
                        "ratio_cpu_best": ratio(sweep_ours, sweep_theirs, "cpu_best_s")},
        "band": {"bikestab": band_ours, **{
            f"bicycleparameters_scan{n}_brentq": {**t, "ratio_wall_best": ratio(band_ours, t, "wall_best_s"),
                                                  "ratio_cpu_best": ratio(band_ours, t, "cpu_best_s")}
            for n, t in band_theirs.items()}},
    }
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    main()
