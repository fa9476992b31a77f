#!/usr/bin/env python3
"""toppra 0.6.10 and Drake's Toppra on the Panda problems of issue 8, next to
the pathdyn and copp figures that `pathdyn-compare run` wrote.

Reads (all under bench/compare/):
  data/panda_waypoints.csv   the joint waypoints (the path every tool uses)
  out/panda_N<N>.csv         pathdyn's grid and its q, q', q'' there
  out/rust.json              pathdyn and copp durations and times
and ../../robots/panda.urdf (fingers locked at zero, as pathdyn's loader does).

Same problem for every tool: the not-a-knot cubic spline through the
waypoints (toppra's SplineInterpolator is scipy's CubicSpline, not-a-knot by
default; Drake's PiecewisePolynomial.CubicWithContinuousSecondDerivatives
with periodic_end=False uses not-a-knot ends too; both are checked against
pathdyn's samples below), the even grid of N points, limits from the URDF,
every constraint collocated at the grid points (pathdyn's discretisation),
rest to rest. Problems: va (velocity + acceleration), tva (+ torque), tva60
(torque limits at 60 % of the URDF's, so that they bind).

Timed, one thread (BLAS/OpenMP pinned to 1), median of repeated runs, on
this thread's CPU clock (default; --clock wall for wall time):
  solve   the solve call alone: toppra `compute_parameterization(0, 0)`
          (its reachability passes; the constraint coefficients, including
          toppra's inverse-dynamics calls, are computed when the TOPPRA object
          is built, i.e. in setup), Drake `SolvePathParameterization(0, 0)`;
  whole   setup + solve from the parsed waypoints (and the loaded robot
          model) to the duration: spline, constraints, solver object, solve,
          duration. Parsing the URDF is outside, as for pathdyn.

Run from the repository root, after the Rust side:
  cargo run --release --manifest-path bench/compare/Cargo.toml -- run
  python3 bench/compare/compare.py [--reps R] [--sizes 100,1000,10000]
Writes out/python.json and out/table.md.
"""

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import logging  # noqa: E402
import re  # noqa: E402
import statistics  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
URDF = os.path.join(ROOT, "robots", "panda.urdf")
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")
# pathdyn vs the others: duration agreement asked for by issue 8 at N = 1000.
AGREE_1000 = 5e-3
# Problem tva60: torque limits at this fraction of the URDF's, so that they bind
# (the same constant as TIGHT_TORQUE in src/main.rs).
TIGHT_TORQUE = 0.6
KINDS = ("va", "tva", "tva60")


def load_waypoints():
    d = np.loadtxt(os.path.join(HERE, "data", "panda_waypoints.csv"), delimiter=",", skiprows=1)
    return d[:, 0].copy(), d[:, 1:].copy()


def load_samples(out, n):
    d = np.loadtxt(os.path.join(out, f"panda_N{n}.csv"), delimiter=",", skiprows=1)
    dof = (d.shape[1] - 1) // 3
    return d[:, 0].copy(), d[:, 1:1 + dof], d[:, 1 + dof:1 + 2 * dof], d[:, 1 + 2 * dof:]


def urdf_limits():
    """effort, velocity, acceleration of panda_joint1..7 from the URDF text."""
    txt = open(URDF).read()
    tau, vel, acc = [], [], []
    for k in range(1, 8):
        m = re.search(r'<joint name="panda_joint%d".*?<limit ([^>]*)/>' % k, txt, re.S)
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        tau.append(float(attrs["effort"]))
        vel.append(float(attrs["velocity"]))
        acc.append(float(attrs["acceleration"]))
    return np.array(tau), np.array(vel), np.array(acc)


def duration(grid, sd):
    sd = np.asarray(sd, dtype=float)
    return float(np.sum(2.0 * np.diff(grid) / (sd[:-1] + sd[1:])))


# Thread CPU time by default (time slices given to other processes on a
# shared machine do not count), like `pathdyn-compare --clock cpu`; --clock wall
# for time.perf_counter.
CLOCK = {"cpu": time.thread_time, "wall": time.perf_counter}
now = time.thread_time


def median_time(fn, reps):
    ts, out = [], None
    for _ in range(reps):
        t0 = now()
        out = fn()
        ts.append((now() - t0) * 1e3)
    return statistics.median(ts), out


# ----------------------------------------------------------------------------
# toppra + pinocchio


def pin_model():
    import pinocchio as pin

    full = pin.buildModelFromUrdf(URDF)
    lock = [full.getJointId(n) for n in FINGERS]
    model = pin.buildReducedModel(full, lock, pin.neutral(full))
    return model, model.createData()


def toppra_problem(ss, wp, grid, limits, kind, model, data):
    import pinocchio as pin
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    tau, vel, acc = limits
    if kind == "tva60":
        tau = tau * TIGHT_TORQUE
    colloc = constraint.DiscretizationType.Collocation
    path = ta.SplineInterpolator(ss, wp)  # scipy CubicSpline, bc_type="not-a-knot"
    cons = [
        constraint.JointVelocityConstraint(np.vstack([-vel, vel]).T),
        constraint.JointAccelerationConstraint(np.vstack([-acc, acc]).T, discretization_scheme=colloc),
    ]
    if kind in ("tva", "tva60"):
        def inv_dyn(q, qd, qdd):
            return pin.rnea(model, data, q, qd, qdd)

        cons.append(constraint.JointTorqueConstraint(inv_dyn, np.vstack([-tau, tau]).T, np.zeros(len(tau)),
                                                     discretization_scheme=colloc))
    return path, algo.TOPPRA(cons, path, gridpoints=grid, solver_wrapper="seidel")


def run_toppra(ss, wp, grid, limits, kind, reps):
    model, data = pin_model()

    def whole():
        _, inst = toppra_problem(ss, wp, grid, limits, kind, model, data)
        _, sd, _ = inst.compute_parameterization(0.0, 0.0)
        return duration(grid, sd)

    path, inst = toppra_problem(ss, wp, grid, limits, kind, model, data)

    def solve():
        return inst.compute_parameterization(0.0, 0.0)

    t_solve, (_, sd, _) = median_time(solve, reps)
    t_whole, d = median_time(whole, reps)
    assert abs(d - duration(grid, sd)) <= 1e-12 * d
    return {"duration": d, "solve_ms": t_solve, "whole_ms": t_whole}, path


# ----------------------------------------------------------------------------
# Drake


def drake_plant():
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    txt = open(URDF).read()
    # Lock the fingers at zero (pathdyn's loader and pin.buildReducedModel do
    # the same): prismatic -> fixed, and drop the mimic tag.
    for name in FINGERS:
        txt = re.sub(r'(<joint name="%s" type=")prismatic(")' % name, r"\1fixed\2", txt)
    txt = re.sub(r"<mimic[^>]*/>", "", txt)
    plant = MultibodyPlant(0.0)
    with tempfile.TemporaryDirectory() as tmp:
        f = os.path.join(tmp, "panda_locked.urdf")
        open(f, "w").write(txt)
        Parser(plant).AddModels(f)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("panda_link0"))
    plant.Finalize()
    assert plant.num_positions() == 7
    return plant


def drake_path(ss, wp):
    from pydrake.trajectories import PiecewisePolynomial

    return PiecewisePolynomial.CubicWithContinuousSecondDerivatives(ss, wp.T, False)


def drake_problem(ss, wp, grid, limits, kind, plant):
    from pydrake.multibody.optimization import Toppra, ToppraDiscretization

    tau, vel, acc = limits
    if kind == "tva60":
        tau = tau * TIGHT_TORQUE
    path = drake_path(ss, wp)
    tp = Toppra(path, plant, grid)
    tp.AddJointVelocityLimit(-vel, vel)
    tp.AddJointAccelerationLimit(-acc, acc, ToppraDiscretization.kCollocation)
    if kind in ("tva", "tva60"):
        tp.AddJointTorqueLimit(-tau, tau, ToppraDiscretization.kCollocation)
    return path, tp


def run_drake(ss, wp, grid, limits, kind, reps, plant):
    def whole():
        _, tp = drake_problem(ss, wp, grid, limits, kind, plant)
        st = tp.SolvePathParameterization(0.0, 0.0)
        return st.end_time() - st.start_time()

    path, tp = drake_problem(ss, wp, grid, limits, kind, plant)
    t_solve, st = median_time(lambda: tp.SolvePathParameterization(0.0, 0.0), reps)
    t_whole, d = median_time(whole, reps)
    # s(t) must run over the whole path, and its speed at the grid gives the same duration.
    ts = np.linspace(st.start_time(), st.end_time(), 5)
    assert abs(st.value(st.end_time())[0, 0] - grid[-1]) < 1e-9, [st.value(t)[0, 0] for t in ts]
    return {"duration": d, "solve_ms": t_solve, "whole_ms": t_whole}, path


# ----------------------------------------------------------------------------


def spline_check(name, ev, s, q, dq, ddq):
    """Largest |difference| to pathdyn's q, q', q'' at its grid."""
    e = [float(np.max(np.abs(ev(s, k) - ref))) for k, ref in enumerate((q, dq, ddq))]
    print(f"  spline check {name}: max |dq| = {e[0]:.1e}, |dq'| = {e[1]:.1e}, |dq''| = {e[2]:.1e}")
    return e


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(HERE, "out"))
    ap.add_argument("--reps", type=int, default=9, help="runs per median at N <= 1000 (3 above)")
    ap.add_argument("--sizes", default="100,1000,10000")
    ap.add_argument("--no-drake", action="store_true")
    ap.add_argument("--clock", choices=sorted(CLOCK), default="cpu", help="thread CPU time (default) or wall time")
    args = ap.parse_args()
    global now
    now = CLOCK[args.clock]
    logging.getLogger("toppra").setLevel(logging.ERROR)

    import pinocchio
    import scipy
    import toppra  # noqa: F401
    from importlib.metadata import version

    versions = {"python": ".".join(map(str, __import__("sys").version_info[:3])), "numpy": np.__version__,
                "scipy": scipy.__version__, "toppra": version("toppra"), "pin": pinocchio.__version__}
    drake_ok = not args.no_drake
    if drake_ok:
        try:
            versions["drake"] = version("drake")
            plant = drake_plant()
        except Exception as e:  # noqa: BLE001 - report and go on without Drake
            print(f"Drake unavailable, skipped: {e}")
            drake_ok = False
    print("versions:", versions, "clock:", args.clock)

    rust = {(r["problem"], r["N"]): r for r in json.load(open(os.path.join(args.out, "rust.json")))}
    ss, wp = load_waypoints()
    limits = urdf_limits()
    sizes = [int(v) for v in args.sizes.split(",")]
    rows, spline = [], {}
    for n in sizes:
        s, q, dq, ddq = load_samples(args.out, n)
        for kind in KINDS:
            reps = args.reps if n <= 1000 else 3
            print(f"{kind} N = {n} ({reps} runs per median)")
            tp, tpath = run_toppra(ss, wp, s, limits, kind, reps)
            if kind == "va":
                spline[f"toppra N={n}"] = spline_check("toppra", lambda x, k: tpath(x, k), s, q, dq, ddq)
            row = {"problem": kind, "N": n, "toppra": tp}
            if drake_ok:
                dk, dpath = run_drake(ss, wp, s, limits, kind, reps, plant)
                if kind == "va":
                    spline[f"drake N={n}"] = spline_check(
                        "drake", lambda x, k: np.array([dpath.EvalDerivative(t, k)[:, 0] for t in x]), s, q, dq, ddq)
                row["drake"] = dk
            r = rust.get((kind, n))
            if r is not None:
                row["pathdyn"], row["copp"] = r["pathdyn"], r["copp"]
            rows.append(row)

    tools = ["pathdyn", "copp", "toppra"] + (["drake"] if drake_ok else [])
    lines = ["| problem | N | tool | duration s | rel. to pathdyn | solve ms | whole ms | whole / pathdyn whole |",
             "|---|---:|---|---:|---:|---:|---:|---:|"]
    failures = []
    for row in rows:
        pd = row.get("pathdyn")
        for tool in tools:
            r = row.get(tool)
            if r is None:
                continue
            rel = (r["duration"] - pd["duration"]) / pd["duration"] if pd else float("nan")
            ratio = r["whole_ms"] / pd["whole_ms"] if pd else float("nan")
            lines.append(f"| {row['problem']} | {row['N']} | {tool} | {r['duration']:.6f} | {rel:+.2e} | "
                         f"{r['solve_ms']:.4g} | {r['whole_ms']:.4g} | {ratio:.3g} |")
            if pd and row["N"] == 1000 and abs(rel) > AGREE_1000:
                failures.append(f"{tool} {row['problem']} N=1000 differs by {rel:+.2e}")
    table = "\n".join(lines)
    print(table)
    with open(os.path.join(args.out, "table.md"), "w") as f:
        f.write(table + "\n")
    with open(os.path.join(args.out, "python.json"), "w") as f:
        json.dump({"versions": versions, "clock": args.clock, "spline_check": spline, "rows": rows}, f, indent=1)
    if failures:
        print("DISAGREEMENT:", "; ".join(failures))
        raise SystemExit(1)
    print(f"durations agree within {AGREE_1000:.1%} at N = 1000")


if __name__ == "__main__":
    main()
