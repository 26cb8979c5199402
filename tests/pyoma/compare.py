"""Our output-only identification against an independent one, pyOMA2
(PyPI `pyoma-2`, Pasca et al. 2022), on the same data: covariance-driven
SSI on both sides, with the same block rows and model orders.

1. A synthetic 3-storey shear building under white-noise floor forces,
   simulated here (SciPy's exact zero-order-hold discretisation, nothing of
   ours), written as a CSV and read by `roller-isolation identify
   --output-only`: both estimators against the known modes, and both
   SSI-cov uncertainties (pyOMA2's `calc_unc`) against each other.
2. The real shake-table frame of data/measured/mdof_mini_shake_table_flex3
   (the bonus event, its sensors' clocks not synchronised, and the
   Northridge event's floors), exactly as it is: ours against pyOMA2's
   modal parameters extracted at our frequencies (`mpe`, order 'find_min').
3. The benchmark of issue 24: 6 channels x 61,440 samples, orders to 100,
   both tools timed on the same file.

Run by .ci/run; exits non-zero on disagreement beyond the tolerances below,
each with its reason. `--record` writes data/measured/pyoma2.json, which
the report's "Identification on real measurements" shows.
"""
import json, os, subprocess, sys, tempfile, time
import numpy as np
from scipy.linalg import expm, eigh

import importlib.metadata, logging
logging.disable(logging.INFO)
os.environ.setdefault("TQDM_DISABLE", "1")
from pyoma2.algorithms import EFDD, SSI
from pyoma2.setup import SingleSetup

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
TOOL = os.environ.get("ROLLER_ISOLATION", os.path.join(ROOT, "target", "debug", "roller-isolation"))
SHAKE = os.path.join(ROOT, "data", "measured", "mdof_mini_shake_table_flex3")


def ours(files, *extra):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "m.json")
        t0 = time.perf_counter()
        subprocess.run([TOOL, "identify", *files, "--json", out, *extra], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        return json.load(open(out)), time.perf_counter() - t0


def shape(m):
    return np.array([complex(s[1], s[2]) for s in m["shape"]])


def same_as_pyoma(br, fs):
    """Our options for pyOMA2's settings: its block rows, and a band to 0.4
    of the sample rate, so that neither decimates (our defaults choose both
    from the data; the comparison is of the estimators on the same input)."""
    return ["--block-rows", str(br), "--band", f"0:{0.4 * fs}"]


def mac(a, b):
    return abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real)


def pyoma(data, fs, br, ordmax, sel, orders=None, ours_first=False):
    """pyOMA2's SSIcov on `data` (samples x channels) and its modal
    parameters at the frequencies `sel`; `br` block rows, as ours takes for
    `ordmax` (ceil(ordmax / channels) + 1, so that (br - 1) channels >= ordmax)."""
    setup = SingleSetup(data, fs=fs)
    # Its hard criteria off but for the damping (ours has none on MPC/MPD:
    # they are reported): the bonus event's clocks are not synchronised, so
    # its shapes are complex (MPC 0.2-0.8), and pyOMA2's default MPC >= 0.5
    # would drop the very poles compared.
    alg = SSI(name="SSIcov", method="cov", br=br, ordmax=ordmax, hc={"xi_max": 0.1, "mpc_lim": 0.0, "mpd_lim": 90.0, "CoV_max": np.inf})
    setup.add_algorithms(alg)
    t0 = time.perf_counter()
    setup.run_by_name("SSIcov")
    elapsed = time.perf_counter() - t0
    fn, xi, phi, how = [], [], [], []
    for k, f in enumerate(sel):
        # Its own rule first (the lowest order where the pole is stable by
        # its soft criteria); where no order qualifies, the pole nearest
        # ours at the order we took it from.
        ladder = ["find_min"] + ([orders[k]] if orders else [])
        for order_in in (ladder[::-1] if ours_first else ladder):
            setup.mpe("SSIcov", sel_freq=[f], order_in=order_in)
            r = setup["SSIcov"].result
            if np.size(r.Fn) == 1 and np.isfinite(np.asarray(r.Fn).ravel()[0]):
                fn.append(float(np.asarray(r.Fn).ravel()[0]))
                xi.append(float(np.asarray(r.Xi).ravel()[0]))
                phi.append(np.asarray(r.Phi).reshape(-1))
                how.append(str(order_in))
                break
        else:
            fn.append(np.nan); xi.append(np.nan); phi.append(np.full(data.shape[1], np.nan)); how.append("none")
    return np.array(fn), np.array(xi), np.array(phi).T, elapsed, how


def shear_building():
    """Masses 1 kg, storey stiffnesses 4000, 3000, 2000 N/m, Rayleigh damping."""
    ks = [4000.0, 3000.0, 2000.0]
    K = np.zeros((3, 3))
    for s, k in enumerate(ks):
        K[s, s] += k
        if s > 0:
            K[s - 1, s - 1] += k
            K[s - 1, s] -= k
            K[s, s - 1] -= k
    alpha, beta = 0.2, 2e-4
    C = alpha * np.eye(3) + beta * K
    w2, phi = eigh(K)
    w = np.sqrt(w2)
    return K, C, w / (2 * np.pi), alpha / (2 * w) + beta * w / 2, phi


def simulate(K, C, fs, n, seed):
    """Floor accelerations under white-noise floor forces, exact for forces
    held over each sample (zero-order hold)."""
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-K, -C]])
    B = np.vstack([np.zeros((3, 3)), np.eye(3)])
    dt = 1.0 / fs
    M = expm(np.block([[A, B], [np.zeros((3, 9))]]) * dt)
    Ad, Bd = M[:6, :6], M[:6, 6:]
    f = np.random.default_rng(seed).standard_normal((n, 3))
    x = np.zeros(6)
    y = np.empty((n, 3))
    for k in range(n):
        y[k] = (A @ x + B @ f[k])[3:]
        x = Ad @ x + Bd @ f[k]
    return y


def write_csv(path, y, fs, names):
    with open(path, "w") as h:
        h.write("time_s," + ",".join(f"{c} [m/s^2]" for c in names) + "\n")
        for k, row in enumerate(y):
            h.write(f"{k / fs:.6f}," + ",".join(f"{v:.9e}" for v in row) + "\n")


def read_x(files):
    """acc_x of each file on the common span of its time column, as our join does."""
    cols, starts = [], []
    for f in files:
        raw = np.genfromtxt(f, delimiter=",", skip_header=1)
        starts.append(raw[0, 0])
        cols.append(raw[:, 2])
    dt = raw[1, 0] - raw[0, 0]
    start = max(starts)
    shifts = [int(round((start - s) / dt)) for s in starts]
    n = min(len(c) - k for c, k in zip(cols, shifts))
    return np.column_stack([c[k:k + n] for c, k in zip(cols, shifts)]), 1.0 / dt


failures = []
record = {"pyoma2": importlib.metadata.version("pyoma-2"), "sets": {}, "timing": {}}


def check(name, ok, what):
    print(("ok   " if ok else "FAIL ") + f"{name}: {what}")
    if not ok:
        failures.append(f"{name}: {what}")


# 1. Synthetic: both against the known modes.
K, C, f_true, z_true, phi_true = shear_building()
with tempfile.TemporaryDirectory() as d:
    fs = 100.0
    y = simulate(K, C, fs, 40_000, seed=3)
    path = os.path.join(d, "ambient.csv")
    write_csv(path, y, fs, ["a1", "a2", "a3"])
    br = -(-40 // 3) + 1
    a, _ = ours([path], "--output-only", "--max-order", "40", *same_as_pyoma(br, fs))
    fn, xi, phi, _, _ = pyoma(y, fs, br, 40, [m["frequency_hz"] for m in a["modes"]])
rows = []
for r in range(3):
    m = min(a["modes"], key=lambda m: abs(m["frequency_hz"] - f_true[r]))
    k = int(np.argmin(abs(fn - f_true[r])))
    row = {"mode": r + 1, "true_hz": f_true[r], "ours_hz": m["frequency_hz"], "pyoma_hz": float(fn[k]),
           "true_zeta": z_true[r], "ours_zeta": m["damping_percent"] / 100, "pyoma_zeta": float(xi[k]),
           "mac_ours_true": mac(shape(m), phi_true[:, r]), "mac_pyoma_true": mac(phi[:, k], phi_true[:, r])}
    rows.append(row)
    # 400 s of data, 100 to 300 periods a mode: frequency 1 %, damping 25 %
    # (the estimate's scatter over records of this length), MAC 0.99; and
    # the two estimators within 0.5 % and 25 % of each other.
    for who in ("ours", "pyoma"):
        check(f"synthetic mode {r + 1} {who}", abs(row[f"{who}_hz"] / f_true[r] - 1) < 0.01
              and abs(row[f"{who}_zeta"] / z_true[r] - 1) < 0.25 and row[f"mac_{who}_true"] > 0.99,
              f"f {row[f'{who}_hz']:.4f} against {f_true[r]:.4f} Hz, zeta {row[f'{who}_zeta']:.5f} against {z_true[r]:.5f}, MAC {row[f'mac_{who}_true']:.4f}")
    check(f"synthetic mode {r + 1} ours vs pyoma", abs(row["ours_hz"] / row["pyoma_hz"] - 1) < 0.005
          and abs(row["ours_zeta"] / row["pyoma_zeta"] - 1) < 0.25, "agreement")
record["sets"]["synthetic"] = rows

# 1a. SSI-cov's modal uncertainty (ours: `identification::subspace_uncertainty`;
# pyOMA2: `calc_unc`, Döhler & Mevel 2013) on the same data, both from 50
# blocks, at the orders ours took each mode from. One order's deviation is
# itself fragile: pyOMA2's own for mode 3 of this record ranges from
# 0.0092 to 0.0187 Hz over orders 20-40 (printed below), a factor 2, as a
# spurious pole comes near the mode at one order and not at the next. So
# each of the six values (3 modes, frequency and damping) must agree
# within that factor 2, and their geometric mean, where a wrong formula
# would show as a bias, within 20 %: six values scattering by about 20 %
# each (half that range) average to 8 %, and 20 % is 2.5 of those. Against
# the truth, the Rust tests hold ours to the scatter over 150 realisations.
with tempfile.TemporaryDirectory() as d:
    path = os.path.join(d, "ambient.csv")
    write_csv(path, y, fs, ["a1", "a2", "a3"])
    a_unc, _ = ours([path], "--output-only", "--max-order", "40", "--blocks", "50", *same_as_pyoma(br, fs))
setup = SingleSetup(y, fs=fs)
setup.add_algorithms(SSI(name="SSIcov", method="cov", br=br, ordmax=40, calc_unc=True, nb=50,
                         hc={"xi_max": 0.1, "mpc_lim": 0.0, "mpd_lim": 90.0, "CoV_max": np.inf}))
setup.run_by_name("SSIcov")
unc_rows = []
for m in a_unc["modes"]:
    setup.mpe("SSIcov", sel_freq=[m["frequency_hz"]], order_in=m["order"])
    res = setup["SSIcov"].result
    row = {"mode": m["mode"], "order": m["order"], "ours_hz": m["frequency_hz"], "pyoma_hz": float(np.ravel(res.Fn)[0]),
           "ours_sd_hz": m["frequency_sd_hz"], "pyoma_sd_hz": float(np.ravel(res.Fn_std)[0]),
           "ours_zeta_sd": m["damping_sd_percent"] / 100, "pyoma_zeta_sd": float(np.ravel(res.Xi_std)[0])}
    unc_rows.append(row)
    rf, rz = row["ours_sd_hz"] / row["pyoma_sd_hz"], row["ours_zeta_sd"] / row["pyoma_zeta_sd"]
    check(f"synthetic mode {m['mode']} uncertainty", 0.5 < rf < 2 and 0.5 < rz < 2,
          f"sd f {row['ours_sd_hz']:.2e} against pyOMA2 {row['pyoma_sd_hz']:.2e} Hz ({rf:.2f}); sd zeta {row['ours_zeta_sd']:.2e} against {row['pyoma_zeta_sd']:.2e} ({rz:.2f}), order {m['order']}")
ratios = [r[k] / r[j] for r in unc_rows for k, j in (("ours_sd_hz", "pyoma_sd_hz"), ("ours_zeta_sd", "pyoma_zeta_sd"))]
mean_ratio = float(np.exp(np.mean(np.log(ratios))))
check("synthetic uncertainty bias", abs(mean_ratio - 1) < 0.2, f"geometric mean of our deviations over pyOMA2's: {mean_ratio:.3f}")
spread = []
for order in range(20, 41, 2):
    setup.mpe("SSIcov", sel_freq=[f_true[2]], order_in=order)
    spread.append(float(np.ravel(setup["SSIcov"].result.Fn_std)[0]))
print(f"pyOMA2's sd of mode 3's frequency over orders 20-40: {min(spread):.4f} to {max(spread):.4f} Hz")
record["uncertainty_mean_ratio"] = mean_ratio
record["uncertainty_pyoma_order_range_hz"] = [min(spread), max(spread)]
record["sets"]["synthetic_uncertainty"] = unc_rows

# 1b. EFDD on the same synthetic data: ours (`identify --output-only` prints
# FDD and EFDD at each mode) against pyOMA2's EFDD at our frequencies and
# against the truth, with the same segments (4,096 samples: ours takes the
# largest power of two giving 16 averages at 65 % overlap). Frequencies are
# enforced: within 1 % of the truth and of each other (a line is 0.6 % of
# mode 1). Damping is recorded, not enforced: each mode's half-power band
# spans 2-7 lines of these segments, and the two bell-and-decrement rules
# (ours: extrema between 90 % and 10 % of the envelope; pyOMA2: 3 peaks
# skipped, up to 20 fitted) are biased in opposite directions by tens of %.
setup = SingleSetup(y, fs=100.0)
setup.add_algorithms(EFDD(name="EFDD", nxseg=4096, method_SD="per", pov=0.65))
setup.run_by_name("EFDD")
setup.mpe("EFDD", sel_freq=[m["frequency_hz"] for m in a["modes"]], MAClim=0.8)
res = setup["EFDD"].result
efdd_rows = []
for k, m in enumerate(a["modes"]):
    f = next(r for r in a["fdd"] if r["mode"] == m["mode"])
    r = int(np.argmin(abs(f_true - m["frequency_hz"])))
    row = {"mode": m["mode"], "true_hz": f_true[r], "ours_hz": f["efdd_hz"], "pyoma_hz": float(np.ravel(res.Fn)[k]),
           "true_zeta": z_true[r], "ours_zeta": f["efdd_damping_percent"] / 100, "pyoma_zeta": float(np.ravel(res.Xi)[k])}
    efdd_rows.append(row)
    check(f"synthetic EFDD mode {m['mode']}", abs(row["ours_hz"] / f_true[r] - 1) < 0.01 and abs(row["pyoma_hz"] / f_true[r] - 1) < 0.01
          and abs(row["ours_hz"] / row["pyoma_hz"] - 1) < 0.01,
          f"f ours {row['ours_hz']:.4f}, pyOMA2 {row['pyoma_hz']:.4f}, true {f_true[r]:.4f} Hz; zeta ours {row['ours_zeta']:.5f}, pyOMA2 {row['pyoma_zeta']:.5f}, true {z_true[r]:.5f} (not enforced)")
record["sets"]["synthetic_efdd"] = efdd_rows

# 1c. A tall frame's ambient test, our defaults against pyOMA2: 11 modes
# from 1.23 Hz (the first bending and torsion modes of a 5-storey steel
# frame, as its data owners give them) to 13.85 Hz, 6 channels, 30,720
# samples at 256 Hz, simulated here (each mode an exact discrete-time
# oscillator under seeded white noise, 1 % sensor noise). Ours runs with no
# option but --output-only: it chooses its band, decimation and block rows
# from the data. pyOMA2 gets the same data decimated by scipy to ours's
# rate and ours's block rows, so the comparison is of the estimators on
# one input. Our modes within 1 % of the truth (120 s hold 150 periods of
# the lowest mode; the closest pair is 3.5 % apart), and pyOMA2's pole at
# each of our frequencies and at our order within 1 % of ours (two SSI-cov
# runs differing only by the decimating filter). At its own lowest stable
# order (`find_min`) pyOMA2's 1.44 Hz pole is 1.24 % off: that order is
# not converged.
import re
from scipy.signal import decimate as scipy_decimate
tall = [(1.23, 0.002), (1.44, 0.002), (2.10, 0.002), (4.02, 0.003), (4.77, 0.003), (6.68, 0.003),
        (7.62, 0.004), (9.67, 0.004), (12.17, 0.005), (12.60, 0.005), (13.85, 0.005)]
fs_tall, n_tall = 256.0, 30_720
rng = np.random.default_rng(11)
q_modes = np.zeros((n_tall, len(tall)))
for r, (f, z) in enumerate(tall):
    w, dt = 2 * np.pi * f, 1 / fs_tall
    a1, a2 = 2 * np.exp(-z * w * dt) * np.cos(w * np.sqrt(1 - z * z) * dt), -np.exp(-2 * z * w * dt)
    e = rng.standard_normal(n_tall) * np.sqrt((1 + a2) * ((1 - a2) ** 2 - a1 * a1) / (1 - a2))
    x1 = x2 = 0.0
    for k in range(n_tall):
        x = a1 * x1 + a2 * x2 + e[k]
        q_modes[k, r], x2, x1 = x, x1, x
shapes_tall = np.array([[np.sin((r + 1) * 0.37 * np.pi * (c + 1) / 6 + 0.3 * r) for r in range(len(tall))] for c in range(6)])
y_tall = q_modes @ shapes_tall.T
y_tall += 0.01 * y_tall.std() * rng.standard_normal(y_tall.shape)
with tempfile.TemporaryDirectory() as d:
    path = os.path.join(d, "tall.csv")
    write_csv(path, y_tall, fs_tall, [f"a{i + 1}" for i in range(6)])
    a_tall, _ = ours([path], "--output-only")
rows_match = re.search(r"(\d+) block rows", a_tall["method"])
q_match = re.search(r"decimated by (\d+)", a_tall["method"])
br_tall, q_tall = int(rows_match.group(1)), int(q_match.group(1)) if q_match else 1
y_dec = scipy_decimate(y_tall, q_tall, axis=0, zero_phase=True) if q_tall > 1 else y_tall
fn_t, xi_t, _, _, _ = pyoma(y_dec, fs_tall / q_tall, br_tall, min(80, (br_tall - 1) * 6), [m["frequency_hz"] for m in a_tall["modes"]],
                            [m["order"] for m in a_tall["modes"]], ours_first=True)
tall_rows = []
found = [m["frequency_hz"] for m in a_tall["modes"]]
for f, z in tall:
    k = int(np.argmin([abs(x - f) for x in found]))
    m = a_tall["modes"][k]
    row = {"true_hz": f, "ours_hz": m["frequency_hz"], "pyoma_hz": float(fn_t[k]), "true_zeta": z,
           "ours_zeta": m["damping_percent"] / 100, "pyoma_zeta": float(xi_t[k])}
    tall_rows.append(row)
    check(f"tall frame {f} Hz", abs(row["ours_hz"] / f - 1) < 0.01 and abs(row["pyoma_hz"] / row["ours_hz"] - 1) < 0.01,
          f"ours {row['ours_hz']:.4f}, pyOMA2 {row['pyoma_hz']:.4f} Hz (decimated by {q_tall}, {br_tall} block rows, chosen by ours)")
record["sets"]["tall_frame"] = tall_rows

# 2. The real shake-table frame, exactly as it is.
for key, event, files_glob in [("bonus", "bonus_event", ["ground", "floor1", "floor2", "floor3"]),
                               ("northridge", "northridge", ["floor1", "floor2", "floor3"])]:
    files = [os.path.join(SHAKE, f"flex3_{event}_{f}.csv") for f in files_glob]
    data, fs = read_x(files)
    br = -(-60 // data.shape[1]) + 1
    a, _ = ours(files, "--output-only", "--channels", "*:acc_x", "--max-order", "60", *same_as_pyoma(br, fs))
    fn, xi, phi, _, how = pyoma(data, fs, br, 60, [m["frequency_hz"] for m in a["modes"]], [m["order"] for m in a["modes"]])
    rows = []
    for k, m in enumerate(a["modes"]):
        row = {"mode": m["mode"], "ours_hz": m["frequency_hz"], "pyoma_hz": float(fn[k]),
               "ours_zeta": m["damping_percent"] / 100, "pyoma_zeta": float(xi[k]),
               "mac": mac(shape(m), phi[:, k]), "mpc": m["mpc"], "pyoma_order": how[k]}
        rows.append(row)
        # Frequencies within 1 %: two SSI-cov runs of one Hankel matrix
        # differ only by pole picking (ours: chains of stable poles; pyOMA2's
        # `find_min`: the lowest stable order). Damping and shape are
        # reported, not enforced: on 2,700 samples of consumer IMUs their
        # order-to-order scatter exceeds any tolerance we could justify.
        check(f"{key} mode {m['mode']}", abs(row["ours_hz"] / row["pyoma_hz"] - 1) < 0.01,
              f"f {row['ours_hz']:.4f} against pyOMA2 {row['pyoma_hz']:.4f} Hz; zeta {100 * row['ours_zeta']:.3f} against {100 * row['pyoma_zeta']:.3f} %; MAC {row['mac']:.3f}")
    record["sets"][key] = rows

# 3. The benchmark: 6 channels x 61,440 samples, orders to 100.
with tempfile.TemporaryDirectory() as d:
    K6 = np.diag([6000.0] * 6) - np.diag([3000.0] * 5, 1) - np.diag([3000.0] * 5, -1)
    K6[-1, -1] = 3000.0
    C6 = 0.3 * np.eye(6) + 1e-4 * K6
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-K6, -C6]])
    fs = 200.0
    M = expm(np.block([[A, np.vstack([np.zeros((6, 6)), np.eye(6)])], [np.zeros((6, 18))]]) / fs)
    f = np.random.default_rng(5).standard_normal((61_440, 6))
    x = np.zeros(12)
    y = np.empty((61_440, 6))
    for k in range(61_440):
        y[k] = (A @ x + np.concatenate([np.zeros(6), f[k]]))[6:]
        x = M[:12, :12] @ x + M[:12, 12:] @ f[k]
    path = os.path.join(d, "bench.csv")
    write_csv(path, y, fs, [f"a{i + 1}" for i in range(6)])
    br = -(-100 // 6) + 1
    ours_runs = [ours([path], "--output-only", "--max-order", "100", *same_as_pyoma(br, fs))[1] for _ in range(3)]
    theirs_runs = [pyoma(y, fs, br, 100, [5.0])[3] for _ in range(3)]
record["timing"] = {
    "what": "6 channels x 61,440 samples, SSI-cov, orders to 100 (ours: the whole `identify` command, reading the CSV; pyOMA2: SSIcov's run on the array in memory)",
    "ours_s": min(ours_runs), "pyoma2_s": min(theirs_runs), "ratio": min(theirs_runs) / min(ours_runs)}
print(f"timing: ours {min(ours_runs):.3f} s (whole command), pyOMA2 {min(theirs_runs):.3f} s (run only): ratio {min(theirs_runs) / min(ours_runs):.1f}")

if "--record" in sys.argv:
    out = os.path.join(ROOT, "data", "measured", "pyoma2.json")
    with open(out + ".tmp", "w") as h:
        json.dump(record, h, indent=1, sort_keys=True)
        h.write("\n")
    os.replace(out + ".tmp", out)
    print(f"wrote {out}")

if failures:
    print(f"{len(failures)} disagreement(s) with pyOMA2 or the known modes", file=sys.stderr)
    sys.exit(1)
