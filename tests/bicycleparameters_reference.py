#!/usr/bin/env python3
"""Reference values of BicycleParameters (moorepants/BicycleParameters) for the bicycles of its
data set, written to tests/data/bicycleparameters_reference.json for tests/bicycleparameters_test.cpp.

Run with the Debian interpreter and the peer extracted (see ../shared/peers/README.md):

    BP_SRC=/tmp/peers/bicycleparameters-e061bc9 DTK_SRC=... YEADON_SRC=... \
    /usr/bin/python3 tests/bicycleparameters_reference.py data/bicycleparameters \
        > tests/data/bicycleparameters_reference.json

For every bicycle: "benchmark" is the peer's reading of <Name>Benchmark.txt
(bicycleparameters.io.load_parameter_text_file); "measured" is the peer's
calculate_benchmark_from_measured of <Name>Measured.txt, each parameter [value, std].

The peer's lambda_from_abc (bicycles measured with h1..h5, d1..d4, d instead of w, gamma, f)
solves sin(lam) = (rF - rR + c cos(lam))/(a + b) by Newton on the nominal values and gives lam the
standard deviation of its starting guess atan(c/(a+b)) (its own comment says this is not right).
"measured_linear" is the same calculation with lam's derivatives taken from the implicit function
theorem instead (the linear propagation the rest of the peer does); the peer's code is otherwise
run unchanged. Only bicycles with such geometry have "measured_linear".
"""
import json
import math
import os
import sys

sys.path.insert(0, os.environ['BP_SRC'])
for k in ('DTK_SRC', 'YEADON_SRC'):
    if os.environ.get(k):
        sys.path.insert(0, os.environ[k])

import uncertainties  # noqa: E402
from uncertainties import umath  # noqa: E402
import bicycleparameters  # noqa: E402,F401
from bicycleparameters import io as bpio  # noqa: E402
from bicycleparameters import main as bpmain  # noqa: E402
from bicycleparameters import geometry as bpgeom  # noqa: E402

NAMES = ['w', 'c', 'lam', 'g', 'rR', 'mR', 'IRxx', 'IRyy', 'xB', 'zB', 'mB', 'IBxx', 'IByy',
         'IBzz', 'IBxz', 'xH', 'zH', 'mH', 'IHxx', 'IHyy', 'IHzz', 'IHxz', 'rF', 'mF', 'IFxx',
         'IFyy']


def pairs(par):
    out = {}
    for n in NAMES:
        v = par[n]
        out[n] = [float(uncertainties.nominal_value(v)), float(uncertainties.std_dev(v))]
    return out


def lam_linear(rF, rR, a, b, c):
    """lam from sin(lam)(a+b) - c cos(lam) = rF - rR, derivatives by the implicit function theorem."""
    nom = [uncertainties.nominal_value(x) for x in (rF, rR, a, b, c)]

    def solve(rf, rr, aa, bb, cc):
        lam = math.atan(cc / (aa + bb))
        for _ in range(100):
            f = math.sin(lam) * (aa + bb) - cc * math.cos(lam) - (rf - rr)
            fp = math.cos(lam) * (aa + bb) + cc * math.sin(lam)
            step = f / fp
            lam -= step
            if abs(step) < 1e-16:
                break
        return lam

    lam = solve(*nom)
    fl = math.cos(lam) * (nom[2] + nom[3]) + nom[4] * math.sin(lam)
    d = [1 / fl, -1 / fl, -math.sin(lam) / fl, -math.sin(lam) / fl, math.cos(lam) / fl]
    wrapped = uncertainties.wrap(solve, [lambda *a, i=i: d[i] for i in range(5)])
    return wrapped(rF, rR, a, b, c)


def main():
    root = sys.argv[1]
    bikes = {}
    bdir = os.path.join(root, 'bicycles')
    for name in sorted(os.listdir(bdir)):
        d = os.path.join(bdir, name)
        if not os.path.isdir(d):
            continue
        entry = {}
        bench = os.path.join(d, 'Parameters', name + 'Benchmark.txt')
        if os.path.exists(bench):
            entry['benchmark'] = pairs(bpio.load_parameter_text_file(bench))
        meas = os.path.join(d, 'RawData', name + 'Measured.txt')
        if os.path.exists(meas):
            mp = bpio.load_parameter_text_file(meas)
            try:
                par, _ = bpmain.calculate_benchmark_from_measured(mp)
            except KeyError as e:  # a Measured.txt without the pendulum data (Silver)
                entry['measured_error'] = 'missing ' + str(e)
            else:
                entry['measured'] = pairs(par)
                if 'w' not in mp:
                    original = bpgeom.lambda_from_abc
                    bpgeom.lambda_from_abc = lam_linear
                    try:
                        par2, _ = bpmain.calculate_benchmark_from_measured(mp)
                    finally:
                        bpgeom.lambda_from_abc = original
                    entry['measured_linear'] = pairs(par2)
        bikes[name] = entry
    json.dump({'source': 'moorepants/BicycleParameters e061bc9c8277, tests/bicycleparameters_reference.py',
               'bicycles': bikes}, sys.stdout, indent=1)
    sys.stdout.write('\n')


if __name__ == '__main__':
    main()
