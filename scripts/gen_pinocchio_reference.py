#!/usr/bin/env python3
"""Reference dynamics from Pinocchio for tests/pinocchio_reference.rs.

Loads robots/ur5.urdf (tip tool0), robots/panda.urdf (tip panda_hand_tcp,
fingers locked at zero) and the default vertical arm (written here with the
numbers of robot::builtin::vertical_arm_urdf for VerticalArm::default()), and
writes for random states (q, qd, qdd): tau = rnea, M = crba (both triangles),
g, C(q, qd) qd, the tip pose and tip Jacobian (LOCAL_WORLD_ALIGNED) and the
joint wrenches data.f, as JSON in crates/pathdyn-core/tests/data/pinocchio/.

Before writing, the data is checked independently of the library under test:
- every robot: M qdd + C qd + g == rnea (CRBA against RNEA), each joint's
  torque equals the projection of its wrench data.f on the joint axis, and at
  rest the last joint's wrench is the last body's weight written in that
  body's frame about its origin (so the frame stated for data.f is the one
  used); the Jacobian against central differences of the tip pose;
- the vertical arm: M, g, C qd, tau, tip pose and Jacobian against the
  closed-form Lagrange model written out below (C from Christoffel symbols of
  the closed-form M, its derivatives by complex step).

Run from the repository root:  python3 scripts/gen_pinocchio_reference.py
"""

import json
import os
import sys

import numpy as np
import pinocchio as pin

SEED = 20261212
STATES = {"ur5": 40, "panda": 40, "vertical_arm": 50}
DIGITS = 12  # significant digits written; the Rust test compares to 1e-9 relative
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "crates", "pathdyn-core", "tests", "data", "pinocchio")

# The default vertical arm (robot/builtin.rs, ERRATA.md).
BASE_INERTIA = 0.5
LINKS = [(0.5, 0.25, 10.0), (0.5, 0.25, 6.0)]  # (length l, com d, mass m)
G = 9.81


def bar_inertia(m, l, d):
    r = d / l
    return m * l * l * (1.0 - 3.0 * r + 3.0 * r * r) / 3.0


def vertical_arm_urdf():
    """The text of vertical_arm_urdf(&VerticalArm::default()), numbers in Python's repr."""
    b = BASE_INERTIA
    s = '<?xml version="1.0"?>\n<robot name="vertical_arm">\n  <link name="base"/>\n'
    s += (f'  <link name="turret">\n    <inertial><origin xyz="0 0 0"/><mass value="0"/>\n'
          f'      <inertia ixx="{b / 2!r}" iyy="{b / 2!r}" izz="{b!r}" ixy="0" ixz="0" iyz="0"/></inertial>\n  </link>\n')
    s += ('  <joint name="joint0" type="continuous">\n    <parent link="base"/><child link="turret"/>\n'
          '    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>\n  </joint>\n')
    for i, (l, d, m) in enumerate(LINKS):
        it = bar_inertia(m, l, d)
        s += (f'  <link name="link{i + 1}">\n    <inertial><origin xyz="0 0 {d!r}"/><mass value="{m!r}"/>\n'
              f'      <inertia ixx="{it!r}" iyy="{it!r}" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>\n  </link>\n')
        parent = "turret" if i == 0 else f"link{i}"
        off = 0.0 if i == 0 else LINKS[i - 1][0]
        s += (f'  <joint name="joint{i + 1}" type="continuous">\n    <parent link="{parent}"/><child link="link{i + 1}"/>\n'
              f'    <origin xyz="0 0 {off!r}"/><axis xyz="0 1 0"/>\n  </joint>\n')
    n = len(LINKS)
    s += (f'  <link name="tip"/>\n  <joint name="tip_joint" type="fixed">\n    <parent link="link{n}"/><child link="tip"/>\n'
          f'    <origin xyz="0 0 {LINKS[-1][0]!r}"/>\n  </joint>\n</robot>\n')
    return s


# ----------------------------------------------------------------------------
# Closed-form Lagrange model of the default vertical arm (independent of
# Pinocchio). Joint 0 turns about z; joints 1, 2 about y, angles from the
# vertical, phi1 = q1, phi2 = q1 + q2. Link i: mass m_i, com d_i, transverse
# inertia I_i about x and y, axial 0.
#   T = 1/2 q0d^2 [Ib + sum_i (m_i rho_i^2 + I_i sin^2 phi_i)] + T_planar
#   rho_1 = d1 sin phi1, rho_2 = l1 sin phi1 + d2 sin phi2 (distance from the z axis)
#   V = g [m1 d1 cos phi1 + m2 (l1 cos phi1 + d2 cos phi2)]

def va_mass_matrix(q):
    (l1, d1, m1), (l2, d2, m2) = LINKS
    i1, i2 = bar_inertia(m1, l1, d1), bar_inertia(m2, l2, d2)
    p1, p2 = q[1], q[1] + q[2]
    rho1 = d1 * np.sin(p1)
    rho2 = l1 * np.sin(p1) + d2 * np.sin(p2)
    m = np.zeros((3, 3), dtype=np.result_type(q, float))
    m[0, 0] = BASE_INERTIA + m1 * rho1 ** 2 + i1 * np.sin(p1) ** 2 + m2 * rho2 ** 2 + i2 * np.sin(p2) ** 2
    c2 = np.cos(q[2])
    m[1, 1] = m1 * d1 ** 2 + i1 + m2 * (l1 ** 2 + d2 ** 2 + 2 * l1 * d2 * c2) + i2
    m[1, 2] = m[2, 1] = m2 * (d2 ** 2 + l1 * d2 * c2) + i2
    m[2, 2] = m2 * d2 ** 2 + i2
    return m


def va_gravity(q):
    (l1, d1, m1), (l2, d2, m2) = LINKS
    p1, p2 = q[1], q[1] + q[2]
    g1 = -G * (m1 * d1 * np.sin(p1) + m2 * (l1 * np.sin(p1) + d2 * np.sin(p2)))
    g2 = -G * m2 * d2 * np.sin(p2)
    return np.array([0.0, g1, g2])


def complex_step(f, q, k, h=1e-30):
    dq = np.array(q, dtype=complex)
    dq[k] += 1j * h
    return np.imag(f(dq)) / h


def va_coriolis(q, qd):
    """C(q, qd) qd from the Christoffel symbols of the closed-form M."""
    dm = [complex_step(va_mass_matrix, q, k) for k in range(3)]  # dM/dq_k
    c = np.zeros(3)
    for i in range(3):
        for j in range(3):
            for k in range(3):
                c[i] += (dm[k][i, j] - 0.5 * dm[i][j, k]) * qd[j] * qd[k]
    return c


def va_tip(q):
    l1, l2 = LINKS[0][0], LINKS[1][0]
    p1, p2 = q[1], q[1] + q[2]
    r = l1 * np.sin(p1) + l2 * np.sin(p2)
    z = l1 * np.cos(p1) + l2 * np.cos(p2)
    return np.array([r * np.cos(q[0]), r * np.sin(q[0]), z])


def va_tip_rotation(q):
    c0, s0 = np.cos(q[0]), np.sin(q[0])
    a = q[1] + q[2]
    rz = np.array([[c0, -s0, 0], [s0, c0, 0], [0, 0, 1]])
    ry = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    return rz @ ry


def va_tip_jacobian(q):
    jv = np.column_stack([complex_step(va_tip, q, k) for k in range(3)])
    c0, s0 = np.cos(q[0]), np.sin(q[0])
    y = np.array([-s0, c0, 0.0])  # the turned y axis
    jw = np.column_stack([[0.0, 0.0, 1.0], y, y])
    return np.vstack([jv, jw])


# ----------------------------------------------------------------------------

def load(name):
    """(model, tip frame id, urdf path relative to the repository, base, tip)."""
    if name == "ur5":
        path, base, tip = "robots/ur5.urdf", "world", "tool0"
        model = pin.buildModelFromUrdf(os.path.join(ROOT, path))
    elif name == "panda":
        path, base, tip = "robots/panda.urdf", "panda_link0", "panda_hand_tcp"
        full = pin.buildModelFromUrdf(os.path.join(ROOT, path))
        # Lock the fingers at zero: their mass joins the hand's body, as our loader does.
        lock = [full.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
        model = pin.buildReducedModel(full, lock, pin.neutral(full))
    else:
        path, base, tip = "crates/pathdyn-core/tests/data/pinocchio/vertical_arm.urdf", "base", "tip"
        with open(os.path.join(ROOT, path), "w") as f:
            f.write(vertical_arm_urdf())
        model = pin.buildModelFromUrdf(os.path.join(ROOT, path))
    assert model.existFrame(tip), tip
    return model, model.getFrameId(tip), path, base, tip


def to_pin_q(model, q):
    """Our joint angles -> Pinocchio's q (a continuous joint is (cos, sin))."""
    out = []
    for jm, qi in zip(model.joints[1:], q):
        if jm.nq == 2:
            out += [np.cos(qi), np.sin(qi)]
        else:
            assert jm.nq == 1
            out.append(qi)
    return np.array(out)


def tip_pose(model, data, qp, fid):
    pin.framesForwardKinematics(model, data, qp)
    return data.oMf[fid].copy()


def rnd(x):
    return float(f"{x:.{DIGITS}g}")


def rows(a):
    a = np.atleast_2d(a)
    return [[rnd(v) for v in r] for r in a]


def vec(a):
    return [rnd(v) for v in np.asarray(a).ravel()]


def close(a, b, tol, what):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(1.0, np.abs(b).max())
    err = np.abs(a - b).max() / scale
    if not err <= tol:
        sys.exit(f"check failed: {what}: relative error {err:.3e} > {tol:.1e}")
    return err


def generate(name, rng):
    model, fid, path, base, tip = load(name)
    data = model.createData()
    n = model.nv
    names = list(model.names)[1:]
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    worst = {}

    def note(key, e):
        worst[key] = max(worst.get(key, 0.0), e)

    states = []
    for _ in range(STATES[name]):
        q = np.empty(n)
        for i, jm in enumerate(model.joints[1:]):
            a, b = (lo[jm.idx_q], hi[jm.idx_q]) if jm.nq == 1 else (-np.pi, np.pi)
            a, b = max(a, -np.pi), min(b, np.pi)
            q[i] = rng.uniform(a, b)
        qd = rng.uniform(-2.0, 2.0, n)
        qdd = rng.uniform(-5.0, 5.0, n)
        q, qd, qdd = (np.round(x, 6) for x in (q, qd, qdd))
        qp = to_pin_q(model, q)

        tau = pin.rnea(model, data, qp, qd, qdd).copy()
        f = [data.f[i].vector.copy() for i in range(1, model.njoints)]  # [force; moment]
        m = pin.crba(model, data, qp).copy()
        m = np.triu(m) + np.triu(m, 1).T
        g = pin.computeGeneralizedGravity(model, data, qp).copy()
        c = pin.rnea(model, data, qp, qd, np.zeros(n)) - g
        pose = tip_pose(model, data, qp, fid)
        pin.computeJointJacobians(model, data, qp)
        jac = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED).copy()

        # Checks independent of the Rust code.
        note("M qdd + C qd + g vs rnea", close(m @ qdd + c + g, tau, 1e-12, f"{name}: M qdd + C qd + g vs rnea"))
        for i, jm in enumerate(model.joints[1:]):
            s = jm.shortname()
            axis = {"X": [1, 0, 0], "Y": [0, 1, 0], "Z": [0, 0, 1]}[s[-1]] if s[-1] in "XYZ" else None
            if axis is None:  # a revolute joint about an unaligned axis
                axis = jm.extract().axis if hasattr(jm.extract(), "axis") else None
            assert axis is not None, s
            part = f[i][3:] if "R" in s else f[i][:3]
            note("tau_i vs axis . f_i", close(np.dot(axis, part), tau[i], 1e-12, f"{name}: tau_{i} vs axis . f"))
        # The frame of data.f: at rest, the last joint carries the last body's
        # weight: force R^T m (-gravity) in the body frame, moment c x force
        # about the body origin (c the body's centre of mass in its frame).
        pin.rnea(model, data, qp, np.zeros(n), np.zeros(n))
        last = model.njoints - 1
        body = model.inertias[last]
        rot = data.oMi[last].rotation
        f_expect = rot.T @ (body.mass * -model.gravity.linear)
        w_expect = np.concatenate([f_expect, np.cross(body.lever, f_expect)])
        note("static f_n vs weight", close(data.f[last].vector, w_expect, 1e-12, f"{name}: static last wrench"))
        h = 1e-6
        jfd = np.zeros((6, n))
        for k in range(n):
            dq = np.zeros(n)
            dq[k] = h
            pp = tip_pose(model, data, to_pin_q(model, q + dq), fid)
            pm = tip_pose(model, data, to_pin_q(model, q - dq), fid)
            jfd[:3, k] = (pp.translation - pm.translation) / (2 * h)
            dr = pp.rotation @ pm.rotation.T  # ~ I + [w]x 2h
            jfd[3:, k] = pin.log3(dr) / (2 * h)
        note("J vs finite differences", close(jac, jfd, 1e-8, f"{name}: J vs finite differences"))
        if name == "vertical_arm":
            note("M vs Lagrange", close(m, va_mass_matrix(q), 1e-13, "vertical arm M vs Lagrange"))
            note("g vs Lagrange", close(g, va_gravity(q), 1e-13, "vertical arm g vs Lagrange"))
            note("C qd vs Christoffel", close(c, va_coriolis(q, qd), 1e-12, "vertical arm C qd vs Christoffel"))
            tau_l = va_mass_matrix(q) @ qdd + va_coriolis(q, qd) + va_gravity(q)
            note("tau vs Lagrange", close(tau, tau_l, 1e-12, "vertical arm tau vs Lagrange"))
            note("tip vs closed form", close(pose.translation, va_tip(q), 1e-14, "vertical arm tip position"))
            note("R vs closed form", close(pose.rotation, va_tip_rotation(q), 1e-14, "vertical arm tip rotation"))
            note("J vs complex step", close(jac, va_tip_jacobian(q), 1e-13, "vertical arm J vs complex step"))

        states.append({
            "q": vec(q), "qd": vec(qd), "qdd": vec(qdd),
            "tau": vec(tau), "M": rows(m), "g": vec(g), "c": vec(c),
            "tip_position": vec(pose.translation), "tip_rotation": rows(pose.rotation),
            "tip_jacobian": rows(jac), "joint_wrench": rows(np.array(f)),
        })

    doc = {
        "robot": name,
        "urdf": path,
        "base": base,
        "tip": tip,
        "joint_names": names,
        "gravity": vec(model.gravity.linear),
        "generator": "scripts/gen_pinocchio_reference.py",
        "pinocchio_version": pin.__version__,
        "numpy_version": np.__version__,
        "seed": SEED,
        "significant_digits": DIGITS,
        "notes": {
            "q": "joint positions, ours (a continuous joint is one angle; Pinocchio's (cos, sin) is built from it)",
            "tau": "pin.rnea(q, qd, qdd), gravity included: tau = M qdd + C qd + g",
            "M": "pin.crba, both triangles filled, row-major",
            "g": "pin.computeGeneralizedGravity",
            "c": "C(q, qd) qd = rnea(q, qd, 0) - g",
            "tip_position": "world position of the tip frame origin (data.oMf[tip].translation)",
            "tip_rotation": "world rotation of the tip frame, row-major (data.oMf[tip].rotation)",
            "tip_jacobian": "6 x n, row-major: rows 0-2 linear velocity of the tip origin, rows 3-5 angular "
                            "velocity, world axes (pin.LOCAL_WORLD_ALIGNED)",
            "joint_wrench": "n x 6: data.f[i] after rnea, [force; moment about the body-i frame origin], the "
                            "spatial force that body i-1 (or the base) exerts on body i through joint i, gravity "
                            "included, in the frame of body i (the child link frame of joint i at the current q, "
                            "= Pinocchio's joint frame); tau_i is its projection on the joint axis",
            "panda": "fingers locked at zero (pin.buildReducedModel), their mass merged into body 7",
        },
        "checks": {k: f"max relative error {v:.2e}" for k, v in worst.items()},
        "states": states,
    }
    out = os.path.join(OUT, f"{name}.json")
    with open(out, "w") as fh:
        json.dump(doc, fh, separators=(",", ":"))
        fh.write("\n")
    print(f"{name}: {n} joints {names}, {len(states)} states, {os.path.getsize(out)} bytes; checks {worst}")


def main():
    os.makedirs(OUT, exist_ok=True)
    rng = np.random.default_rng(SEED)
    for name in ("ur5", "panda", "vertical_arm"):
        generate(name, rng)


if __name__ == "__main__":
    main()
