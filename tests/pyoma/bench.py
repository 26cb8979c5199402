"""pyOMA2 timed on a recording CSV, for `cargo xtask bench` (ssi-cov): its
covariance-driven SSI (SSIcov's run: Hankel matrix, realisation and poles at
every order) with the block rows ours takes for TOP_ORDER, ceil(TOP / channels)
+ 1. Its pole picking is not timed (a user clicks on the diagram or runs
`mpe`). Prints {"tool": ..., "median_ms": ...} as JSON.

Usage: python3 tests/pyoma/bench.py RECORDING.csv TOP_ORDER [RUNS]
"""
import importlib.metadata, json, logging, os, sys, time
os.environ.setdefault("TQDM_DISABLE", "1")
logging.disable(logging.INFO)
import numpy as np
from pyoma2.algorithms import SSI
from pyoma2.setup import SingleSetup

csv, top = sys.argv[1], int(sys.argv[2])
runs = int(sys.argv[3]) if len(sys.argv) > 3 else 3
data = np.genfromtxt(csv, delimiter=",", comments="#", skip_header=0, names=None)
data = data[~np.isnan(data).any(axis=1)]
t, y = data[:, 0], data[:, 1:]
fs = 1.0 / (t[1] - t[0])
br = -(-top // y.shape[1]) + 1
times = []
for _ in range(runs):
    setup = SingleSetup(y, fs=fs)
    setup.add_algorithms(SSI(name="SSIcov", method="cov", br=br, ordmax=top))
    t0 = time.perf_counter()
    setup.run_by_name("SSIcov")
    times.append(time.perf_counter() - t0)
times.sort()
print(json.dumps({"tool": f"pyOMA2 {importlib.metadata.version('pyoma-2')} (SSIcov to order {top}, {br} block rows)", "median_ms": 1e3 * times[len(times) // 2]}))
