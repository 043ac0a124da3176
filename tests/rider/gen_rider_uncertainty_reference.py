#!/usr/bin/env python3
"""Reference standard deviations of the bicycles with riders (tests/rider_uncertainty_test.cpp).

For every rider+bicycle combination of bikestab's copy of the BicycleParameters data set (the
CFG files), BicycleParameters' Bicycle(bike).add_rider(rider, reCalc=True) with its own
`uncertainties` ufloats: the 26 benchmark parameters' nominal values and standard deviations
(the bicycle's uncertainty propagated through its combine_bike_rider; the rider has none), and
the bicycle's own standard deviations before the rider. For the bicycles whose lam the peer computes
by lambda_from_abc (measured by perpendicular distances: it gives lam the standard deviation of its
Newton starting guess, tests/bicycleparameters_reference.py explains), "std_linear" is the same
add_rider with that one function's derivatives from the implicit function theorem (that file's
lam_linear), the linear propagation the rest of the peer does. Run as gen_rider_reference.py is:

  BP_SRC=/tmp/peers/bicycleparameters-e061bc9 YEADON_SRC=/tmp/peers/yeadon-9740437 \\
  DTK_SRC=/tmp/peers/dynamicisttoolkit-95e401d \\
  /usr/bin/python3 tests/rider/gen_rider_uncertainty_reference.py > tests/data/rider_uncertainty_reference.json
"""
import contextlib
import json
import os
import shutil
import sys
import tempfile
import warnings

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from peer_imports import bp, yeadon  # noqa: E402
from bicycleparameters import geometry as bpgeom  # noqa: E402
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from bicycleparameters_reference import lam_linear  # noqa: E402

KEYS = ['w', 'c', 'lam', 'g', 'rR', 'mR', 'IRxx', 'IRyy', 'xB', 'zB', 'mB', 'IBxx', 'IByy',
        'IBzz', 'IBxz', 'xH', 'zH', 'mH', 'IHxx', 'IHyy', 'IHzz', 'IHxz', 'rF', 'mF', 'IFxx', 'IFyy']
_DENSITIES = {k: dict(v) for k, v in yeadon.Human.segmental_densities.items()}


def split(par):
    nom, std = {}, {}
    for k in KEYS:
        v = par[k]
        nom[k] = float(getattr(v, 'nominal_value', v))
        std[k] = float(getattr(v, 'std_dev', 0.0))
    return nom, std


def main():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    tmp = tempfile.mkdtemp(prefix='bp-rider-u-')
    data = os.path.join(tmp, 'data')
    shutil.copytree(os.path.join(root, 'data', 'bicycleparameters'), data)
    combos = []
    rdir = os.path.join(data, 'riders')
    for rider in sorted(os.listdir(rdir)):
        raw = os.path.join(rdir, rider, 'RawData')
        if not os.path.isdir(raw):
            continue
        for c in sorted(f for f in os.listdir(raw) if f.endswith('YeadonCFG.txt')):
            bike = c[len(rider):-len('YeadonCFG.txt')]
            if not os.path.isdir(os.path.join(data, 'bicycles', bike)):
                continue
            def with_rider():
                with contextlib.redirect_stdout(sys.stderr), warnings.catch_warnings():
                    warnings.simplefilter('ignore')
                    for k, v in _DENSITIES.items():
                        yeadon.Human.segmental_densities[k] = dict(v)
                    b = bp.Bicycle(bike, pathToData=data)
                    _, own = split(dict(b.parameters['Benchmark']))
                    b.add_rider(rider, reCalc=True)
                return b, own
            b, own_std = with_rider()
            nom, std = split(b.parameters['Benchmark'])
            entry = {'bicycle': bike, 'rider': rider, 'preset': bike.lower() + '+' + rider.lower(),
                     'parameters': nom, 'std': std, 'bicycle_std': own_std}
            measured_only = not os.path.exists(os.path.join(data, 'bicycles', bike, 'Parameters',
                                                            bike + 'Benchmark.txt'))
            if measured_only and 'w' not in b.parameters['Measured']:
                original = bpgeom.lambda_from_abc
                bpgeom.lambda_from_abc = lam_linear
                try:
                    b2, own2 = with_rider()
                finally:
                    bpgeom.lambda_from_abc = original
                entry['std_linear'] = split(b2.parameters['Benchmark'])[1]
                entry['bicycle_std_linear'] = own2
            combos.append(entry)
    shutil.rmtree(tmp, ignore_errors=True)
    json.dump({'generator': 'tests/rider/gen_rider_uncertainty_reference.py',
               'bicycleparameters': getattr(bp, '__version__', '?'), 'combos': combos},
              sys.stdout, indent=1)
    sys.stdout.write('\n')


if __name__ == '__main__':
    main()
