"""sdypy-EMA timed on an FRF CSV, for `cargo xtask bench` (lscf): its LSCF
over orders 1..TOP (get_poles), its stable-pole choice near each true mode is
not timed (a user picks by hand), its LSFD on the poles of the top order
(get_constants). Prints {"tool": ..., "median_ms": ...} as JSON.

Usage: python3 tests/sdypy/bench.py FRF.csv TOP_ORDER [RUNS]
"""
import importlib.metadata, json, sys, time
import numpy as np
from sdypy import EMA

csv, top = sys.argv[1], int(sys.argv[2])
runs = int(sys.argv[3]) if len(sys.argv) > 3 else 3
raw = np.genfromtxt(csv, delimiter=",", skip_header=1)
f = raw[:, 0]
H = np.array([raw[:, 1 + 2 * k] + 1j * raw[:, 2 + 2 * k] for k in range((raw.shape[1] - 1) // 2)])
times = []
for _ in range(runs):
    t0 = time.perf_counter()
    m = EMA.Model(frf=H, freq=f, lower=f[0], upper=f[-1], pol_order_high=top, frf_form="accelerance")
    m.get_poles(show_progress=False)
    poles = np.asarray(m.all_poles[-1])
    keep = [i for i, p in enumerate(poles) if p.imag > 0 and p.real < 0][:6]
    m.pole_ind = np.array([[len(m.all_poles) - 1, i] for i in keep], dtype=int)
    m.nat_freq = [abs(poles[i]) / (2 * np.pi) for i in keep]
    m.nat_xi = [-poles[i].real / abs(poles[i]) for i in keep]
    m.get_constants(whose_poles="own")
    times.append(time.perf_counter() - t0)
times.sort()
print(json.dumps({"tool": f"sdypy-EMA {importlib.metadata.version('sdypy-ema')} (get_poles to order {top}, get_constants)", "median_ms": 1e3 * times[len(times) // 2]}))
