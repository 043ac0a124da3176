#!/usr/bin/python3
"""A rider on a bicycle: bikestab (bench/rider_bench.cpp) against BicycleParameters'
Bicycle.add_rider(reCalc=True), measured in the same run (docs/BENCHMARKS.md).

    BP_SRC=/tmp/peers/bicycleparameters-e061bc9 YEADON_SRC=/tmp/peers/yeadon-9740437 \\
    DTK_SRC=/tmp/peers/dynamicisttoolkit-95e401d \\
      /usr/bin/python3 bench/rider_vs_bicycleparameters.py build/release/bench/rider_bench

BicycleParameters: Bicycle('Browser') loaded once (its files read, outside the timing); each timed
call copies the bicycle's parameters and runs add_rider('Jason', reCalc=True): yeadon.Human from
the two files, the fsolve of the posture, the transformation and combine_bike_rider. bikestab:
BM_RiderOnBicycle, from the text of the four files to the 26 parameters. Best of --repeat.
"""
import argparse
import contextlib
import copy
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import warnings

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'tests', 'rider'))
from peer_imports import bp  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('rider_bench')
    ap.add_argument('--n', type=int, default=20)
    ap.add_argument('--repeat', type=int, default=5)
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    tmp = tempfile.mkdtemp(prefix='bp-bench-')
    data = os.path.join(tmp, 'data')
    shutil.copytree(os.path.join(root, 'data', 'bicycleparameters'), data)
    with contextlib.redirect_stdout(sys.stderr), warnings.catch_warnings():
        warnings.simplefilter('ignore')
        bike = bp.Bicycle('Browser', pathToData=data)
    saved = copy.deepcopy(bike.parameters['Benchmark'])

    def once():
        bike.parameters['Benchmark'] = copy.deepcopy(saved)
        bike.hasRider = False
        with contextlib.redirect_stdout(sys.stderr), warnings.catch_warnings():
            warnings.simplefilter('ignore')
            bike.add_rider('Jason', reCalc=True)

    best = float('inf')
    for _ in range(a.repeat):
        t0 = time.perf_counter()
        for _ in range(a.n):
            once()
        best = min(best, (time.perf_counter() - t0) / a.n)
    out = subprocess.run([a.rider_bench, '--benchmark_filter=BM_RiderOnBicycle', '--benchmark_format=json',
                          '--benchmark_repetitions=%d' % a.repeat], check=True, capture_output=True, text=True)
    runs = [b for b in json.loads(out.stdout)['benchmarks'] if b.get('run_type') == 'iteration']
    ours = min(b['real_time'] for b in runs) * {'us': 1e-6, 'ns': 1e-9, 'ms': 1e-3}[runs[0]['time_unit']]
    shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps({'bicycleparameters_add_rider_s': best, 'bikestab_rider_on_bicycle_s': ours,
                      'ratio': best / ours}, indent=1))


if __name__ == '__main__':
    main()
