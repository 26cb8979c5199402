"""Our solutions against OpenSees (PyPI `openseespy`), the engine structural
engineers use, on the same FE model: the frame of data/building.toml built
from OpenSees's elasticBeamColumn elements (lumped mass, rotational springs
k_beta to the ground at each level, as the chosen readings say), with the
bearing of data/bearing.toml as a zeroLength element whose two materials
reproduce Eq. (2) (ElasticMultiLinear: f_s,max f1(u / d), a nonlinear elastic
saturating law) and Eq. (3) under the pre-slip reading (ElasticPP: stiffness
f_D,max / d, yield displacement d). Run by .ci/run; exits non-zero on
disagreement beyond the tolerances below, each with its reason.

1. The fixed-base sway frequencies (Table 1's f_num): OpenSees's eigen of
   the same elements against ours (`model::Building::modes`).
2. The bearing's force statically, before any dynamics: a displacement-
   controlled cycle to +-3 d and back, OpenSees's element force against
   Eqs. (2)-(3) with the pre-slip y (elastic-perfectly-plastic, size d).
3. The six inputs of Table 2 on the fixed base and on the bearing: our exact
   solutions (examples/opensees_cases.rs: every FE DOF, Rayleigh damping
   alpha M + beta K on the whole model, which OpenSees's `rayleigh` makes)
   against OpenSees's Newmark average acceleration at steps of about 0.625
   and 0.3125 ms (the record's step divided by whole numbers; at 1.25 ms the
   frame's 500 Hz column modes are not resolved and OpenSees's change between
   two steps no longer bounds its error). The tolerance
   of each peak is OpenSees's own convergence: its change between the two
   steps, three times the error a second-order method has left at the finer
   one (Richardson: a third of the change), and at least 1e-6 of the peak.

The column mass is lumped at the nodes with `mass` rather than given to the
elements with `-mass`: with `-mass`, OpenSees 3.7.1 solves the same
frequencies (1e-9) but its ground-motion load is some 6 % larger than the
mass it vibrates with (measured on this frame: the undamped top-floor peak
of El Centro 14.10 mm against 13.36 mm from ours, from scipy's lsim on a
numpy build of the same matrices, and from OpenSees itself with the mass at
the nodes).

`--record` writes data/opensees.json (the numbers and OpenSees's times),
which the report's Performance section shows.
"""
import json, os, subprocess, sys, tempfile, time
import numpy as np
import openseespy.opensees as ops

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
# OpenSees's two time steps, s: the coarse one, and half of it. The record's
# step is divided by the whole number that brings it nearest the coarse one.
STEP_S = 0.625e-3


def refinements(dt):
    k = max(1, round(dt / STEP_S))
    return [k, 2 * k]


def cases():
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "cases.json")
        subprocess.run(["cargo", "run", "--quiet", "--locked", "-p", "roller-isolation", "--example", "opensees_cases", "--", out],
                       cwd=ROOT, check=True, stderr=subprocess.DEVNULL)
        return json.load(open(out))


def build(doc, kind):
    """The FE frame in OpenSees; returns the level nodes (0 = base)."""
    f = doc["frame"]
    ops.wipe()
    ops.model("basic", "-ndm", 2, "-ndf", 3)
    col = f["column"]
    heights = np.concatenate([[0.0], np.cumsum(f["storey_heights_m"])])
    per = f["elements_per_storey"]
    ys = [0.0]
    for s in range(len(f["storey_heights_m"])):
        ys.extend(heights[s] + (heights[s + 1] - heights[s]) * np.arange(1, per + 1) / per)
    for i, y in enumerate(ys):
        ops.node(i + 1, 0.0, float(y))
    levels = [1 + per * l for l in range(len(heights))]
    ops.geomTransf("Linear", 1)
    assert f["column_mass"] == "Lumped", f"the comparison builds lumped column mass, the readings say {f['column_mass']}"
    for e in range(len(ys) - 1):
        ops.element("elasticBeamColumn", e + 1, e + 1, e + 2, col["a_m2"], col["e_pa"], col["i_m4"], 1)
    # The lumped column mass at the nodes, half of each element's at each end
    # (as ours: no rotary inertia), and the floors' (`mass` sets a node's
    # mass, so each node's is summed first).
    node_mass = {}
    for e in range(len(ys) - 1):
        half = 0.5 * col["mass_per_length_kg_m"] * (ys[e + 1] - ys[e])
        for node in (e + 1, e + 2):
            node_mass[node] = node_mass.get(node, 0.0) + half
    for l, m in enumerate(f["floor_masses_kg"]):
        node_mass[levels[l + 1]] += m
    restraint = f["restraint"]
    assert "Grounded" in restraint, f"the comparison builds springs to the ground, the readings say {restraint}"
    k = restraint["Grounded"]["k_nm_per_rad"]
    ops.uniaxialMaterial("Elastic", 1, k)
    tag = 1000
    for node in levels[1:]:
        tag += 1
        x, y = ops.nodeCoord(node)
        ops.node(tag, x, y)
        ops.fix(tag, 1, 1, 1)
        # In the frame's K, so in beta K: Rayleigh on.
        ops.element("zeroLength", tag, tag, node, "-mat", 1, "-dir", 3, "-doRayleigh", 1)
    if kind == "fixed":
        ops.fix(1, 1, 1, 1)
    else:
        # The base plate: free horizontally on the bearing, held vertically and in rotation.
        ops.fix(1, 0, 1, 1)
        node_mass[1] += f["base_mass_kg"]
    for node, m in node_mass.items():
        ops.mass(node, m, m, 0.0)
    if kind != "fixed":
        b = doc["bearing"]
        d = b["d_m"]
        ops.uniaxialMaterial("ElasticMultiLinear", 2, 0.0, "-strain", -1.0, -d, d, 1.0,
                             "-stress", -b["restoring_max_n"], -b["restoring_max_n"], b["restoring_max_n"], b["restoring_max_n"])
        ops.uniaxialMaterial("ElasticPP", 3, b["preslip_max_n"] / d, d)
        ops.node(999, 0.0, 0.0)
        ops.fix(999, 1, 1, 1)
        ops.element("zeroLength", 999, 999, 1, "-mat", 2, 3, "-dir", 1, 1)
    return levels


def eigen(doc):
    levels = build(doc, "fixed")
    n = len(doc["fe_frequencies_hz"])
    lam = ops.eigen("-fullGenLapack", n)
    return [float(np.sqrt(l) / (2 * np.pi)) for l in lam]


def bearing_force_check(doc):
    """The bearing alone, displaced statically through a cycle: its force
    against Eqs. (2)-(3) with the pre-slip y; the largest difference, N."""
    ops.wipe()
    ops.model("basic", "-ndm", 1, "-ndf", 1)
    b = doc["bearing"]
    d = b["d_m"]
    ops.node(1, 0.0)
    ops.node(2, 0.0)
    ops.fix(1, 1)
    ops.uniaxialMaterial("ElasticMultiLinear", 2, 0.0, "-strain", -1.0, -d, d, 1.0,
                         "-stress", -b["restoring_max_n"], -b["restoring_max_n"], b["restoring_max_n"], b["restoring_max_n"])
    ops.uniaxialMaterial("ElasticPP", 3, b["preslip_max_n"] / d, d)
    ops.element("zeroLength", 1, 1, 2, "-mat", 2, 3, "-dir", 1, 1)
    # A known spring beside it, so that the tangent never vanishes beyond d
    # (a singular system): its force is taken off below.
    k0 = b["restoring_max_n"] / d
    ops.uniaxialMaterial("Elastic", 4, k0)
    ops.element("zeroLength", 2, 1, 2, "-mat", 4, "-dir", 1)
    ops.timeSeries("Linear", 1)
    ops.pattern("Plain", 1, 1)
    ops.load(2, 1.0)
    ops.constraints("Plain")
    ops.numberer("Plain")
    ops.system("FullGeneral")
    ops.test("NormDispIncr", 1e-14, 50)
    ops.algorithm("Newton")
    path = np.concatenate([np.linspace(0, 3 * d, 61), np.linspace(3 * d, -3 * d, 121)[1:], np.linspace(-3 * d, 2 * d, 101)[1:]])
    worst, y, u_prev = 0.0, 0.0, 0.0
    for u in path[1:]:
        ops.integrator("DisplacementControl", 2, 1, float(u - u_prev))
        ops.analysis("Static")
        assert ops.analyze(1) == 0, f"static step to u = {u} did not converge"
        force = ops.eleResponse(1, "force")[1]
        # Eq. (3), pre-slip: y follows u within +-d, stops there while pushed outward.
        y = float(np.clip(y + (u - u_prev), -d, d))
        ours = b["restoring_max_n"] * np.clip(u / d, -1, 1) + b["preslip_max_n"] * y / d
        worst = max(worst, abs(force - ours))
        u_prev = u
    return worst


def transient(doc, case, refine):
    """OpenSees's response at the record's samples: (base u, top u, top
    a_abs) histories, and the wall time, s."""
    levels = build(doc, case["kind"])
    ra = doc["rayleigh"]
    ops.rayleigh(ra["alpha_per_s"], ra["beta_s"], 0.0, 0.0)
    dt = case["dt_s"]
    ag = np.array(case["accel_m_s2"])
    ops.timeSeries("Path", 1, "-dt", dt, "-values", *ag.tolist())
    ops.pattern("UniformExcitation", 1, 1, "-accel", 1)
    ops.constraints("Plain")
    ops.numberer("RCM")
    ops.system("BandGeneral")
    ops.test("NormDispIncr", 1e-12, 100)
    ops.algorithm("Newton")
    ops.integrator("Newmark", 0.5, 0.25)
    ops.analysis("Transient")
    base, top = levels[0], levels[-1]
    out = np.zeros((3, len(ag)))
    start = time.perf_counter()
    for i in range(1, len(ag)):
        if ops.analyze(refine, dt / refine) != 0:
            raise RuntimeError(f"{case['record']} {case['kind']}: OpenSees did not converge at t = {i * dt} s")
        out[0, i] = ops.nodeDisp(base, 1) if case["kind"] == "isolated" else 0.0
        out[1, i] = ops.nodeDisp(top, 1)
        # UniformExcitation solves for the motion relative to the ground.
        out[2, i] = ops.nodeAccel(top, 1) + ag[i]
    return out, time.perf_counter() - start


def main():
    record = "--record" in sys.argv
    doc = cases()
    failures, rows = [], []
    theirs = eigen(doc)
    ours = doc["fe_frequencies_hz"]
    # Same elements, same lumping: the two eigensolvers' round-off.
    f_off = max(abs(a - b) / b for a, b in zip(theirs, ours))
    print(f"fixed-base frequencies: OpenSees {['%.4f' % f for f in theirs]} Hz, ours {['%.4f' % f for f in ours]} Hz: largest relative difference {f_off:.1e}")
    if f_off > 1e-6:
        failures.append(f"frequencies differ by {f_off:.1e} (tolerance 1e-6: the same model)")
    force_off = bearing_force_check(doc)
    scale = doc["bearing"]["restoring_max_n"] + doc["bearing"]["preslip_max_n"]
    print(f"bearing force, static cycle to +-3 d: largest difference {force_off:.2e} N of {scale:.3f} N")
    if force_off > 1e-9 * scale:
        failures.append(f"the bearing's static force differs by {force_off:.1e} N (tolerance 1e-9 of its plateau: the same law)")
    for case in doc["cases"]:
        runs = [transient(doc, case, k) for k in refinements(case["dt_s"])]
        (fine, seconds), (mid, _) = runs[-1], runs[-2]
        ours_h = case["ours"]
        mine = [np.array(ours_h["base"]["u_m"]) if case["kind"] == "isolated" else np.zeros(len(case["accel_m_s2"])),
                np.array(ours_h["top"]["u_m"]), np.array(ours_h["top"]["a_abs_m_s2"])]
        row = {"record": case["record"], "compression": case["compression"], "kind": case["kind"],
               "opensees_seconds": seconds, "ours_seconds": ours_h["seconds"], "opensees_step_s": case["dt_s"] / refinements(case["dt_s"])[-1]}
        for name, q in [("base_u", 0), ("top_u", 1), ("top_a_abs", 2)]:
            if case["kind"] == "fixed" and q == 0:
                continue
            peak_os, peak_mid, peak_ours = np.abs(fine[q]).max(), np.abs(mid[q]).max(), np.abs(mine[q]).max()
            tol = max(3 * abs(peak_os - peak_mid), 1e-6 * peak_os)
            corr = float(np.corrcoef(fine[q], mine[q])[0, 1])
            row[name] = {"opensees": peak_os, "ours": peak_ours, "tolerance": tol, "correlation": corr}
            verdict = "ok" if abs(peak_ours - peak_os) <= tol else "DIFFERS"
            print(f"{case['record']} x{case['compression']} {case['kind']} {name}: OpenSees {peak_os:.6e}, ours {peak_ours:.6e}, "
                  f"|diff| {abs(peak_ours - peak_os):.1e} (tolerance {tol:.1e}), history correlation {corr:.6f}: {verdict}")
            if verdict != "ok":
                failures.append(f"{case['record']} x{case['compression']} {case['kind']} {name}")
        print(f"   OpenSees {seconds:.2f} s at step {row['opensees_step_s']:.2e} s, ours {ours_h['seconds']:.3f} s ({ours_h['stats']})")
        rows.append(row)
    if record:
        import importlib.metadata
        summary = {"opensees": importlib.metadata.version("openseespy"), "step_s": [STEP_S, STEP_S / 2],
                   "frequencies_hz": {"opensees": theirs, "ours": ours, "largest_relative_difference": f_off},
                   "bearing_static_force_difference_n": force_off, "cases": rows}
        path = os.path.join(ROOT, "data", "opensees.json")
        with open(path + ".tmp", "w") as fh:
            json.dump(summary, fh, indent=1, sort_keys=True)
            fh.write("\n")
        os.replace(path + ".tmp", path)
        print(f"wrote {path}")
    if failures:
        print("disagreements: " + "; ".join(failures))
        sys.exit(1)


if __name__ == "__main__":
    main()
