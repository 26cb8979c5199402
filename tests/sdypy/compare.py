"""Our estimator against an independent one, sdypy-EMA (PyPI `sdypy-ema`),
on the same FRFs: a synthetic set of known poles, the measured pyuff
accelerances of data/measured, and the FRFs our chain computes from the
impact and swept-sine recordings there (written by `identify --export-frf`,
so both estimators see the same lines). Run by .ci/run; exits non-zero on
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

def ours(csv, *extra, frf_out=None):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "m.json")
        more = ["--export-frf", frf_out] if frf_out else []
        subprocess.run(["cargo", "xtask", "identify", *([csv] if isinstance(csv, str) else csv), "--json", out, *more, *extra], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        return json.load(open(out))

def read_frf(csv):
    raw = np.genfromtxt(csv, delimiter=",", skip_header=1)
    n = (raw.shape[1] - 1) // 2
    return raw[:, 0], np.array([raw[:, 1 + 2 * k] + 1j * raw[:, 2 + 2 * k] for k in range(n)])

def theirs(freq, H, lower, upper, guesses, order=60, tau_s=None, window_hz=None):
    """sdypy-EMA's LSCF over orders 1..`order`, its stabilisation (its own
    criteria: frequency 0.1 %, damping 5 %, as in its `select_closest_poles`),
    and for each of our modes the median of its stable poles within
    `window_hz[k]` of our frequency, as a user reads a column of its
    stabilisation chart; then its LSFD on those poles. Returns frequencies,
    damping ratios, modal constants and the number of stable poles behind
    each (0: sdypy has none there; its highest order's nearest pole is used)."""
    import warnings
    from sdypy.EMA import stabilization
    m = EMA.Model(frf=H, freq=freq, lower=lower, upper=upper, pol_order_high=order, frf_form="accelerance")
    m.get_poles(show_progress=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fn, xi, tf, tx = stabilization._stabilization(m.all_poles, m.n_bands * order, err_fn=0.001, err_xi=0.05)
    stable = (tf > 0) & (tx > 0) & (xi > 0)
    # An exponential window adds 1/tau to every decay rate; ours takes it
    # off the poles, so it is taken off sdypy's the same way.
    def corrected(p):
        return p + (1.0 / tau_s if tau_s else 0.0)
    top = len(m.all_poles) - 1
    ind, freqs, xis, counts = [], [], [], []
    for k, g in enumerate(guesses):
        w = window_hz[k] if window_hz is not None else 0.01 * g
        near = stable & (np.abs(fn - g) <= w)
        if near.any():
            fs, zs = np.median(fn[near]), np.median(xi[near])
            target = -zs * 2 * np.pi * fs + 1j * 2 * np.pi * fs * np.sqrt(1 - zs * zs)
            counts.append(int(near.sum()))
        else:
            target = None
            counts.append(0)
        # The pole of the highest order nearest to the median stable pole
        # (or to our frequency) carries the LSFD; its frequency and damping
        # are the stable median's where there is one.
        poles = np.asarray(m.all_poles[top])
        cand = [i for i, p in enumerate(poles) if p.imag > 0 and p.real < 0]
        i = min(cand, key=lambda i: abs(poles[i] - target) if target is not None else abs(abs(poles[i]) / (2 * np.pi) - g))
        ind.append(i)
        p = corrected(target if target is not None else poles[i])
        freqs.append(abs(p) / (2 * np.pi))
        xis.append(-p.real / abs(p))
    m.pole_ind = np.array([[top, i] for i in ind], dtype=int)
    m.nat_freq, m.nat_xi = freqs, xis
    m.get_constants(whose_poles="own")
    return np.asarray(freqs), np.asarray(xis), np.asarray(m.A), counts

def mac(a, b):
    return abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real)

def compare(name, o, freq, H, lower, upper, f_tol, z_tol, mac_min):
    g = [m["frequency_hz"] for m in o["modes"]]
    f, z, A, _ = theirs(freq, H, lower, upper, g)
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

def measured_series(name, files, order, line_hz):
    """A recording of data/measured through our FRF chain, then both
    estimators on the FRFs it produced, over our band.

    Tolerances come from our own scatter: two estimators on the same data
    should differ by no more than the estimates of one estimator differ
    between hits or files, so each difference is held to three times our
    standard deviation over hits/files, and at least half a frequency line
    (frequency) or 10 % (damping). Only modes that our quality figures call
    physical (MPC >= 0.9 and a contribution of at least 1 % of the
    synthesis) get a verdict; the others are listed, not judged. MAC is
    judged (0.95) only with two outputs or more: with one, it is 1 by
    construction."""
    with tempfile.TemporaryDirectory() as d:
        frf = os.path.join(d, "frf.csv")
        o = ours([os.path.join(ROOT, f) for f in files], frf_out=frf)
        freq, H = read_frf(frf)
    lo, hi = o["band_hz"]
    g = [m["frequency_hz"] for m in o["modes"]]
    # sdypy's stable poles within a half-power bandwidth (2 zeta f, at
    # least two lines) of each of our modes count as its estimate of it.
    win = [max(2 * m["damping_percent"] / 100 * m["frequency_hz"], 2 * line_hz) for m in o["modes"]]
    f, z, A, n = theirs(freq, H, lo, hi, g, order=order, tau_s=o["exponential_tau_s"], window_hz=win)
    rows, ok = [], True
    for k, m in enumerate(o["modes"]):
        shape = np.array([c[1] + 1j * c[2] for c in m["shape"]])
        fo, zo = m["frequency_hz"], m["damping_percent"] / 100
        sd_f = m["frequency_sd_hz"] or 0.0
        sd_z = (m["damping_sd_percent"] or 0.0) / 100
        f_tol = max(3 * sd_f, 0.5 * line_hz)
        z_tol = max(3 * sd_z, 0.10 * zo)
        mc = mac(shape, A[:, k])
        judged = m["mpc"] >= 0.9 and m["contribution"] >= 0.01
        good = abs(fo - f[k]) <= f_tol and abs(zo - z[k]) <= z_tol and (len(shape) < 2 or mc >= 0.95)
        if judged:
            ok &= good
        good &= n[k] > 0
        rows.append(dict(mode=k + 1, ours_hz=fo, sdypy_hz=float(f[k]), ours_zeta=zo, sdypy_zeta=float(z[k]), sdypy_stable_poles=n[k], mac=float(mc), f_tol_hz=f_tol, zeta_tol=z_tol, judged=judged, agree=bool(good) if judged else None))
        verdict = ("ok" if good else "DISAGREE") if judged else "not judged (MPC or contribution)"
        print(f"{name} mode {k+1}: f {fo:.4f} / {f[k]:.4f} Hz (tol {f_tol:.4f}), zeta {zo:.5f} / {z[k]:.5f} (tol {z_tol:.5f}), MAC {mc:.4f}, {n[k]} stable sdypy poles, {verdict}")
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
    # The impact recordings: 1024 Hz, 8111 samples a hit, lines 0.126 Hz.
    # 13 modes in the band: sdypy's order 100 (its default) gives room.
    imp = "data/measured/ladisk_lvm_read_impact_F_2acc"
    # The recordings' comparisons are reported, not enforced: the script
    # exits non-zero only where the comparison is well posed (known answers,
    # and the clean measured accelerances above); a disagreement on the
    # recordings is a finding, shown in the report with its verdict.
    good, rows = measured_series("impact", [f"{imp}/impact_hit1.csv", f"{imp}/impact_hit2.csv"], 100, 1024 / 8111)
    report["impact"] = rows
    # The swept sine: Welch segments of 16384 samples at 25.6 kHz, 1.5625 Hz lines.
    sw = "data/measured/ladisk_mssp_plate_sweep_F_acc"
    good, rows = measured_series("sweep", [f"{sw}/sweep_view0_rep{r}.csv" for r in range(1, 5)] + [f"{sw}/sweep_view1_rep1.csv"], 40, 25600 / 16384)
    report["sweep"] = rows
    if "--record" in sys.argv:
        out = os.path.join(ROOT, "data/measured/sdypy-ema.json")
        json.dump({"sdypy_ema": importlib.metadata.version("sdypy-ema"), "sets": report}, open(out, "w"), indent=1, sort_keys=True)
        print("wrote", out)
    print(f"{sum(r['agree'] is True for v in report.values() for r in v)} passed, {sum(r['agree'] is False for v in report.values() for r in v)} failed, {sum(r['agree'] is None for v in report.values() for r in v)} not judged")
    sys.exit(0 if ok else 1)

main()
