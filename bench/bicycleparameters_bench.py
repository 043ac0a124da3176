#!/usr/bin/env python3
"""The peer's time for what bench/bicycleparameters_bench.cpp times: BicycleParameters'
load_parameter_text_file + calculate_benchmark_from_measured of a Measured.txt (with its
`uncertainties` propagation), and the load of a Benchmark.txt. Run with the Debian python3 and
BP_SRC (DTK_SRC, YEADON_SRC) set as in ../shared/peers/README.md:

    /usr/bin/python3 bench/bicycleparameters_bench.py data/bicycleparameters [n]
"""
import os
import sys
import time

sys.path.insert(0, os.environ['BP_SRC'])
for k in ('DTK_SRC', 'YEADON_SRC'):
    if os.environ.get(k):
        sys.path.insert(0, os.environ[k])
from bicycleparameters import io as bpio  # noqa: E402
from bicycleparameters import main as bpmain  # noqa: E402


def per_call(f, n):
    f()
    best = float('inf')
    for _ in range(3):
        t = time.perf_counter()
        for _ in range(n):
            f()
        best = min(best, (time.perf_counter() - t) / n)
    return best


root = sys.argv[1]
n = int(sys.argv[2]) if len(sys.argv) > 2 else 20
b = os.path.join(root, 'bicycles')
for name in ('Browser', 'Rigid'):
    path = os.path.join(b, name, 'RawData', name + 'Measured.txt')
    t = per_call(lambda: bpmain.calculate_benchmark_from_measured(bpio.load_parameter_text_file(path)), n)
    print(f'{name}Measured.txt -> benchmark: {t * 1e6:.0f} us')
path = os.path.join(b, 'Browser', 'Parameters', 'BrowserBenchmark.txt')
print(f'BrowserBenchmark.txt load: {per_call(lambda: bpio.load_parameter_text_file(path), n) * 1e6:.0f} us')
