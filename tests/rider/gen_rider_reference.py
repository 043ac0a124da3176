#!/usr/bin/env python3
"""Reference numbers for bikestab's Yeadon rider (tests/rider_test.cpp), from the peers.

Runs the yeadon package and BicycleParameters (chrisdembia/yeadon, moorepants/BicycleParameters,
extracted as /work/shared/peers/README.md says) on bikestab's copy of the BicycleParameters data
set (data/bicycleparameters), and prints one JSON document:

  humans:  for every <Rider>YeadonMeas.txt and each of its <Rider><Bike>YeadonCFG.txt, the
           yeadon.Human's mass, mass centre and inertia tensor in the configuration of the file
           (the Human is re-configured with set_CFG_dict, because yeadon.Human(meas, cfg) reads the
           CFG file but leaves its segments in the zero configuration), and the same human with
           every one of the 21 angles set to a test value (a configuration exercising every joint);
  combos:  for every rider+bicycle combination (the CFG files), BicycleParameters'
           Bicycle(bike).add_rider(rider, reCalc=True): the 26 benchmark parameters with the rider
           computed by yeadon, the rider's own mass, mass centre and inertia in the benchmark
           frame, the solved joint angles, and the bicycle's benchmark parameters without rider.

Usage (from the project root):
  BP_SRC=/tmp/peers/bicycleparameters-e061bc9 YEADON_SRC=/tmp/peers/yeadon-9740437 \
  DTK_SRC=/tmp/peers/dynamicisttoolkit-95e401d \
  /usr/bin/python3 tests/rider/gen_rider_reference.py > tests/data/rider_reference.json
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
import numpy as np  # noqa: E402
from bicycleparameters.io import remove_uncertainties  # noqa: E402

KEYS = ['w', 'c', 'lam', 'g', 'rR', 'mR', 'IRxx', 'IRyy', 'xB', 'zB', 'mB', 'IBxx', 'IByy',
        'IBzz', 'IBxz', 'xH', 'zH', 'mH', 'IHxx', 'IHyy', 'IHzz', 'IHxz', 'rF', 'mF', 'IFxx', 'IFyy']
# every configuration angle away from zero (radians), within yeadon's bounds
TEST_CFG = {'somersault': 0.3, 'tilt': -0.2, 'twist': 0.4, 'PTsagittalFlexion': 0.25,
            'PTbending': -0.15, 'TCspinalTorsion': 0.2, 'TCsagittalSpinalFlexion': 0.1,
            'CA1extension': -0.6, 'CA1adduction': 0.3, 'CA1rotation': 0.5,
            'CB1extension': -0.4, 'CB1abduction': -0.25, 'CB1rotation': -0.35,
            'A1A2extension': -0.8, 'B1B2extension': -0.5, 'PJ1extension': -1.2,
            'PJ1adduction': 0.1, 'PK1extension': -0.9, 'PK1abduction': -0.12,
            'J1J2flexion': 1.1, 'K1K2flexion': 0.7}


_DENSITIES = {k: dict(v) for k, v in yeadon.Human.segmental_densities.items()}


def human(*args):
    # yeadon.Human.scale_human_by_mass scales the class's density table in place, so that each
    # Human depends on those built before it; start every one from the published table, as a
    # fresh process would.
    for k, v in _DENSITIES.items():
        yeadon.Human.segmental_densities[k] = dict(v)
    return yeadon.Human(*args)


def body(h):
    return {'mass': float(h.mass), 'com': [float(x) for x in np.asarray(h.center_of_mass).ravel()],
            'inertia': np.asarray(h.inertia, dtype=float).tolist()}


def peer_speeds(par):
    # the weave and capsize speeds of BicycleParameters' eigenvalues (run_peer.py's scan)
    sys.path.insert(0, os.environ.get('PEERS_DIR', '/work/shared/peers'))
    import run_peer
    peer = run_peer.import_peer()
    crit = run_peer.critical_speeds(peer, par, 0.0, 20.0, n=4001)
    return {'weave_speed': crit['weave_speed'], 'capsize_speed': crit['capsize_speed']}


def main():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    tmp = tempfile.mkdtemp(prefix='bp-rider-')
    data = os.path.join(tmp, 'data')
    shutil.copytree(os.path.join(root, 'data', 'bicycleparameters'), data)
    humans, combos = [], []
    rdir = os.path.join(data, 'riders')
    for rider in sorted(os.listdir(rdir)):
        raw = os.path.join(rdir, rider, 'RawData')
        meas = os.path.join(raw, rider + 'YeadonMeas.txt')
        cfgs = sorted(f for f in os.listdir(raw) if f.endswith('YeadonCFG.txt'))
        with contextlib.redirect_stdout(sys.stderr), warnings.catch_warnings():
            warnings.simplefilter('ignore')
            h = human(meas)
            entry = {'rider': rider, 'cfg': None, **body(h)}
            humans.append(entry)
            h.set_CFG_dict(dict(TEST_CFG))
            humans.append({'rider': rider, 'cfg': 'test', **body(h)})
            for c in cfgs:
                h = human(meas, os.path.join(raw, c))
                h.set_CFG_dict(h.CFG.copy())
                humans.append({'rider': rider, 'cfg': c, **body(h)})
        for c in cfgs:
            bike = c[len(rider):-len('YeadonCFG.txt')]
            if not os.path.isdir(os.path.join(data, 'bicycles', bike)):
                continue
            with contextlib.redirect_stdout(sys.stderr), warnings.catch_warnings():
                warnings.simplefilter('ignore')
                for k, v in _DENSITIES.items():
                    yeadon.Human.segmental_densities[k] = dict(v)
                b = bp.Bicycle(bike, pathToData=data)
                own = remove_uncertainties(dict(b.parameters['Benchmark']))
                b.add_rider(rider, reCalc=True)
            par = remove_uncertainties(dict(b.parameters['Benchmark']))
            rp = b.riderPar['Benchmark']
            cfg = {k: float(v) for k, v in b.human.CFG.items()}
            has_file = os.path.exists(os.path.join(data, 'bicycles', bike, 'Parameters',
                                                   bike + 'Benchmark.txt'))
            combos.append({'bicycle': bike, 'rider': rider,
                           'bicycle_source': 'Benchmark.txt' if has_file else 'computed from Measured.txt',
                           'bicycle_parameters': {k: float(own[k]) for k in KEYS},
                           'parameters': {k: float(par[k]) for k in KEYS},
                           'rider_benchmark': {k: float(v) for k, v in rp.items()},
                           'configuration': cfg,
                           **peer_speeds({k: float(par[k]) for k in KEYS})})
    shutil.rmtree(tmp, ignore_errors=True)
    json.dump({'generator': 'tests/rider/gen_rider_reference.py',
               'yeadon': getattr(yeadon, '__version__', '?'),
               'bicycleparameters': getattr(bp, '__version__', '?'),
               'test_cfg': TEST_CFG, 'humans': humans, 'combos': combos},
              sys.stdout, indent=1)
    sys.stdout.write('\n')


if __name__ == '__main__':
    main()
