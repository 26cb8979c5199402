"""Fig. 11 by SciPy's BDF against our exact solution: the free vibration of
the building on its bearings (examples/fig11_case.rs writes the case: M, C,
K and Gamma of Eq. (6), the bearing's laws of Eqs. (2)-(5) as plateaus and
d, the released state, the output times, our solution and our times).

SciPy's `solve_ivp(method="BDF")` is the peer a reader would reach for: a
variable-order implicit method for stiff problems, here with the analytic
Jacobian of the same equations. It is run at the bearing file's tolerances
and at rtol 1e-9; the check is convergence towards ours: at rtol 1e-9
SciPy's base and top-floor displacements must be at least ten times nearer
ours than at the file's tolerance (three decades of rtol; measured: 400
times), and within 1e-5 of the peak (a local tolerance of 1e-9 over some
10^4 steps bounds the global error of an adaptive method by about that;
measured: 1.3e-8 and 1.9e-8). Run by .ci/run; exits non-zero on
disagreement.

`--record` writes data/scipy.json (the numbers and SciPy's times, the
median of 3 runs), which the report's Performance section shows beside our
exact solver's time on the same case.
"""
import json, os, subprocess, sys, tempfile, time
import numpy as np
from scipy.integrate import solve_ivp
import scipy

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def case():
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "fig11.json")
        subprocess.run(["cargo", "run", "--quiet", "--locked", "-p", "roller-isolation", "--example", "fig11_case", "--", out],
                       cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
        return json.load(open(out))


def model(c):
    """Eq. (6) with the bearing's force on DOF 0: x = [u, v, y]."""
    m = np.array(c["mass_kg"])
    minv = np.linalg.inv(m)
    minv_k = minv @ np.array(c["stiffness_n_m"])
    minv_c = minv @ np.array(c["damping_n_s_m"])
    b = c["bearing"]
    dof = b["dof"]
    minv_r = minv[:, dof]
    n = m.shape[0]
    fs, fp, fv, d, preslip = b["restoring_max_n"], b["preslip_max_n"], b["velocity_max_n"], b["d_m"], b["preslip"]

    def f1(x):
        return min(max(x / d, -1.0), 1.0)

    def slope(x):
        return 1.0 / d if abs(x) < d else 0.0

    def ydot(y, vb):
        if not preslip:
            return 0.0
        return 0.0 if (abs(y) >= d and y * vb > 0.0) else vb

    def rhs(t, x):
        u, v, y = x[:n], x[n:2 * n], x[2 * n]
        h = fs * f1(u[dof]) + fp * f1(y) + fv * f1(v[dof])
        dx = np.empty_like(x)
        dx[:n] = v
        dx[n:2 * n] = -minv_k @ u - minv_c @ v - minv_r * h
        dx[2 * n] = ydot(y, v[dof])
        return dx

    def jac(t, x):
        u, v, y = x[:n], x[n:2 * n], x[2 * n]
        j = np.zeros((2 * n + 1, 2 * n + 1))
        j[:n, n:2 * n] = np.eye(n)
        j[n:2 * n, :n] = -minv_k
        j[n:2 * n, n:2 * n] = -minv_c
        j[n:2 * n, dof] -= minv_r * fs * slope(u[dof])
        j[n:2 * n, n + dof] -= minv_r * fv * slope(v[dof])
        j[n:2 * n, 2 * n] -= minv_r * fp * slope(y)
        if preslip:
            j[2 * n, n + dof] = 0.0 if (abs(y) >= d and y * v[dof] > 0.0) else 1.0
        return j

    x0 = np.concatenate([c["u0_m"], c["v0_m_s"], [c["y0_m"]]])
    return rhs, jac, x0, n


def bdf(c, rtol, atol, runs):
    rhs, jac, x0, n = model(c)
    t = np.array(c["t_s"])
    times, sol = [], None
    for _ in range(runs):
        start = time.perf_counter()
        sol = solve_ivp(rhs, (t[0], t[-1]), x0, method="BDF", jac=jac, rtol=rtol, atol=atol, t_eval=t)
        times.append(time.perf_counter() - start)
    if not sol.success:
        sys.exit(f"SciPy BDF at rtol {rtol}: {sol.message}")
    return sol, float(np.median(times)), n


def main():
    record = "--record" in sys.argv
    c = case()
    ours_base, ours_top = np.array(c["ours"]["base_u_m"]), np.array(c["ours"]["top_u_m"])
    tol = c["tolerances"]
    runs = 3 if record else 1
    results, ok = [], True
    for rtol, atol in [(tol["rtol"], tol["atol"]), (1e-9, 1e-12)]:
        sol, seconds, n = bdf(c, rtol, atol, runs)
        base, top = sol.y[0], sol.y[n - 1]
        diff = {
            "base": float(np.max(np.abs(base - ours_base)) / np.max(np.abs(ours_base))),
            "top": float(np.max(np.abs(top - ours_top)) / np.max(np.abs(ours_top))),
        }
        results.append({"rtol": rtol, "atol": atol, "seconds": seconds, "steps": int(sol.t.size), "nfev": int(sol.nfev),
                        "njev": int(sol.njev), "nlu": int(sol.nlu), "max_difference_of_peak": diff})
        print(f"SciPy BDF rtol {rtol:.0e}: {seconds * 1e3:.0f} ms ({sol.nfev} f, {sol.njev} J, {sol.nlu} LU); "
              f"largest difference from ours, of the peak: base {diff['base']:.2e}, top {diff['top']:.2e}")
    coarse, fine = results[0]["max_difference_of_peak"], results[1]["max_difference_of_peak"]
    for k in ("base", "top"):
        if not 10 * fine[k] <= coarse[k]:
            print(f"FAIL {k}: SciPy does not converge towards ours ({coarse[k]:.2e} at rtol {tol['rtol']}, {fine[k]:.2e} at 1e-9)")
            ok = False
        if fine[k] > 1e-5:
            print(f"FAIL {k}: SciPy at rtol 1e-9 is {fine[k]:.2e} of the peak from ours (limit 1e-5)")
            ok = False
    ours_s = c["ours"]["seconds_exact"]
    print(f"ours exact: {ours_s * 1e3:.2f} ms; SciPy BDF at the file's tolerance: {results[0]['seconds'] * 1e3:.0f} ms, "
          f"{results[0]['seconds'] / ours_s:.0f} x ours")
    if record:
        summary = {"scipy_version": scipy.__version__, "numpy_version": np.__version__, "case": "Fig. 11 free vibration on bearings, level model",
                   "outputs": len(c["t_s"]), "ours_seconds_exact": ours_s, "ours_seconds_trbdf2": c["ours"]["seconds_trbdf2"],
                   "ours_seconds_exact_with_energy": c["ours"]["seconds_exact_with_energy"],
                   "ours_stats": c["ours"]["stats"], "scipy_bdf": results}
        path = os.path.join(ROOT, "data", "scipy.json")
        with open(path, "w") as fh:
            json.dump(summary, fh, indent=1, sort_keys=True)
            fh.write("\n")
        print(f"wrote {path}")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
