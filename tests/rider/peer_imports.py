"""The field's Python tools imported for bikestab's reference scripts and peer benchmarks.

yeadon, DynamicistToolKit and BicycleParameters come from the folders named by YEADON_SRC,
DTK_SRC and BP_SRC (extracted as /work/shared/peers/README.md says); matplotlib without a display,
plotly absent, and BicycleParameters' import-time chatter and warnings kept off standard output
(the scripts print their JSON there). `from peer_imports import bp, yeadon`.
"""
import contextlib
import os
import sys
import warnings

for var in ('YEADON_SRC', 'DTK_SRC', 'BP_SRC'):
    if os.environ.get(var):
        sys.path.insert(0, os.path.abspath(os.environ[var]))
os.environ.setdefault('MPLBACKEND', 'Agg')
sys.modules.setdefault('plotly', None)

import yeadon  # noqa: E402,F401

with contextlib.redirect_stdout(sys.stderr), warnings.catch_warnings():
    warnings.simplefilter('ignore')
    import bicycleparameters as bp  # noqa: E402,F401
    import bicycleparameters.io  # noqa: E402,F401
    import bicycleparameters.geometry  # noqa: E402,F401
