"""Our estimator against an independent one, sdypy-EMA (PyPI `sdypy-ema`),
on the same FRFs: a synthetic set of known poles and the measured pyuff
accelerances of data/measured. Run by .ci/run; exits non-zero on
disagreement beyond the tolerances below, each with its reason.

sdypy-EMA's LSCF poles are taken at its highest order, the pole nearest to
each of ours, and its LSFD (`get_constants`) fits their modal constants:
the comparison is of the two estimators' poles and shapes, not of two
pole-picking rules (sdypy's `select_closest_poles` searches a 50 Hz window
and takes one pole for two modes 1 Hz apart).
"""
import importlib.metadata, json, os, subprocess, sys, tempfile
import numpy as np
from sdypy import EMA

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

def ours(csv, *extra):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "m.json")
        subprocess.run(["cargo", "xtask", "identify", csv, "--json", out, *extra], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        return json.load(open(out))

def theirs(freq, H, lower, upper, guesses, order=60):
    m = EMA.Model(frf=H, freq=freq, lower=lower, upper=upper, pol_order_high=order, frf_form="accelerance")
    m.get_poles(show_progress=False)
    top = len(m.all_poles) - 1
    poles = np.asarray(m.all_poles[top])
    ind = []
    for g in guesses:
        cand = [i for i, p in enumerate(poles) if p.imag > 0 and p.real < 0]
        ind.append(min(cand, key=lambda i: abs(abs(poles[i]) / (2 * np.pi) - g)))
    m.pole_ind = np.array([[top, i] for i in ind], dtype=int)
    m.nat_freq = [abs(poles[i]) / (2 * np.pi) for i in ind]
    m.nat_xi = [-poles[i].real / abs(poles[i]) for i in ind]
    m.get_constants(whose_poles="own")
    return np.asarray(m.nat_freq), np.asarray(m.nat_xi), np.asarray(m.A)

def mac(a, b):
    return abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real)

def compare(name, o, freq, H, lower, upper, f_tol, z_tol, mac_min):
    g = [m["frequency_hz"] for m in o["modes"]]
    f, z, A = theirs(freq, H, lower, upper, g)
    rows, ok = [], True
    for k, m in enumerate(o["modes"]):
        shape = np.array([c[1] + 1j * c[2] for c in m["shape"]])
        df = abs(m["frequency_hz"] - f[k]) / f[k]
        dz = abs(m["damping_percent"] / 100 - z[k]) / z[k]
        mc = mac(shape, A[:, k])
        good = df < f_tol and dz < z_tol and mc > mac_min
        ok &= good
        rows.append(dict(mode=k + 1, ours_hz=m["frequency_hz"], sdypy_hz=float(f[k]), ours_zeta=m["damping_percent"] / 100, sdypy_zeta=float(z[k]), mac=float(mc), agree=bool(good)))
        print(f"{name} mode {k+1}: f {m['frequency_hz']:.4f} / {f[k]:.4f} Hz, zeta {m['damping_percent']/100:.5f} / {z[k]:.5f}, MAC {mc:.4f} {'ok' if good else 'DISAGREE'}")
    return ok, rows

def synthetic():
    # Four modes, 0.05 Hz lines to 200 Hz, five points: known answers for both.
    modes = [(23.0, 0.01), (61.5, 0.008), (62.4, 0.008), (140.0, 0.015)]
    x = (np.arange(5) + 0.37) / 5.1
    shapes = [np.sin((r + 1) * np.pi * x) for r in range(4)]
    f = np.arange(1, 4001) * 0.05
    w = 2 * np.pi * f
    H = np.zeros((5, f.size), complex)
    for (fr, zr), ph in zip(modes, shapes):
        wr = 2 * np.pi * fr
        H += np.outer(ph * ph[0], -w**2 / (wr**2 - w**2 + 2j * zr * wr * w))
    return f, H, modes

def main():
    ok = True
    report = {}
    # Synthetic: both estimators against each other (and the truth, for us).
    f, H, modes = synthetic()
    with tempfile.TemporaryDirectory() as d:
        p = os.path.join(d, "syn.csv")
        cols = ["freq_hz"] + [f"p{k}_{s} [(m/s^2)/N]" for k in range(5) for s in ("re", "im")]
        data = np.column_stack([f] + [c for k in range(5) for c in (H[k].real, H[k].imag)])
        np.savetxt(p, data, delimiter=",", header=",".join(cols), comments="", fmt="%.12g")
        o = ours(p)
    # Noise-free: both should be within 1e-4 in f; damping within 2 %; MAC 0.999.
    good, rows = compare("synthetic", o, f, H, 1.0, 200.0, 1e-4, 0.02, 0.999)
    ok &= good and len(o["modes"]) == len(modes)
    report["synthetic"] = rows
    # The measured pyuff accelerances, 1 Hz lines. Damping of 0.01-0.06 %
    # gives half-power widths of 0.1-0.6 Hz, under one line: two estimators
    # on such sparse lines may differ by tens of percent in damping (40 %
    # allowed) while agreeing in frequency to a small part of a line (0.05 %,
    # a half line at 1000 Hz) and in shape (MAC 0.95).
    csv = os.path.join(ROOT, "data/measured/ladisk_pyuff_accelerance_frf/frf_accelerance.csv")
    raw = np.genfromtxt(csv, delimiter=",", skip_header=1)
    fm = raw[1:, 0]
    Hm = np.array([raw[1:, 1 + 2 * k] + 1j * raw[1:, 2 + 2 * k] for k in range(3)])
    o = ours(csv, "--unit", "*=(m/s^2)/N")
    good, rows = compare("pyuff", o, fm, Hm, 1.0, 1000.0, 5e-4, 0.40, 0.95)
    ok &= good
    report["pyuff"] = rows
    if "--record" in sys.argv:
        out = os.path.join(ROOT, "data/measured/sdypy-ema.json")
        json.dump({"sdypy_ema": importlib.metadata.version("sdypy-ema"), "sets": report}, open(out, "w"), indent=1, sort_keys=True)
        print("wrote", out)
    print(f"{sum(r['agree'] for v in report.values() for r in v)} passed, {sum(not r['agree'] for v in report.values() for r in v)} failed")
    sys.exit(0 if ok else 1)

main()
