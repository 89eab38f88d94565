"""The bundled spatial mechanisms: 8-UPS Gough-Stewart, 4-RSS point delta, dual UR5.

Structure (mobility, idle motions, DOF, redundancy), j against closed forms (Plucker lines,
leg forces along the forearms), against the reciprocal-screw j, against finite differences of
IK, virtual work along paths, load sharing of the dual arm, generated files up to date, and
bad input.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pkmtorque as pk
from pkmtorque import paths, screw

ROOT = Path(__file__).resolve().parents[1]
URDF = ROOT / "urdf"
H = 1e-6  # [m, rad] finite-difference step


def _load_tool():
    spec = importlib.util.spec_from_file_location(
        "make_spatial_urdf", ROOT / "tools" / "make_spatial_urdf.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _distribute():
    """pkmtorque's distribute with the methods it needs, or None while it is being built."""
    try:
        from pkmtorque.distribution import METHODS, distribute
    except ImportError:
        return None
    if not {"minmax", "minnorm"} <= set(METHODS):
        return None
    return distribute


@pytest.fixture(scope="module")
def stewart():
    return pk.load(URDF / "stewart8.yaml")


@pytest.fixture(scope="module")
def delta():
    return pk.load(URDF / "delta4.yaml")


@pytest.fixture(scope="module")
def dual():
    return pk.load(URDF / "dual_ur5.yaml")


# ---------------------------------------------------------------------- helpers
def _pose_of(rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
    return np.concatenate([position, pin.rpy.matrixToRpy(rotation)])


def fd_twist_actuation(mech, q: np.ndarray, h: float = H) -> np.ndarray:
    """j by central differences of IK: column k of j^T is d(actuators)/d(twist_k).

    The task twist directions are world-aligned: translations of the end-effector origin and
    rotations about world axes through it (R -> exp(h e_k) R), so that tau . qdot_act =
    w . twist with w = j tau the wrench (forces, moments about the origin).
    """
    m = mech.frame_placement(q, mech.end_effector)
    task = mech.task
    full = len(task) == 6
    jt = np.zeros((mech.n_actuated, len(task)))
    for k in range(len(task)):
        values = []
        for sign in (1.0, -1.0):
            if not full:
                pose = mech.pose(q).copy()
                pose[k] += sign * h
            elif k < 3:
                d = np.zeros(3)
                d[k] = sign * h
                pose = _pose_of(m.rotation, m.translation + d)
            else:
                d = np.zeros(3)
                d[k - 3] = sign * h
                pose = _pose_of(pin.exp3(d) @ m.rotation, m.translation)
            values.append(mech.actuator_values(mech.ik(pose, q)))
        jt[:, k] = (values[0] - values[1]) / (2 * h)
    return jt.T


def virtual_work_gap(mech, q_path: np.ndarray, w: np.ndarray) -> tuple[float, float]:
    """Work of the actuators and of the wrench along a configuration path.

    tau_k = pinv(j_k) w (so j_k tau_k = w exactly); the actuators' work is the trapezoidal
    sum of tau . d q_act, the wrench's that of w . twist with twist = [d p; log3(R_k+1 R_k^T)]
    (world axes, about the moving origin). Returns (|W_act - W_ext|, sum |w . twist_k|).
    """
    js = mech.actuation_matrix(q_path)
    taus = np.array([np.linalg.pinv(j) @ w for j in js])
    acts = np.array([mech.actuator_values(q) for q in q_path])
    rows = mech.task_map.blocks[0].rows
    w_act = w_ext = scale = 0.0
    for k in range(len(q_path) - 1):
        a = mech.frame_placement(q_path[k], mech.end_effector)
        b = mech.frame_placement(q_path[k + 1], mech.end_effector)
        twist = np.concatenate(
            [b.translation - a.translation, pin.log3(b.rotation @ a.rotation.T)]
        )[rows]
        w_act += 0.5 * (taus[k] + taus[k + 1]) @ (acts[k + 1] - acts[k])
        w_ext += w @ twist
        scale += abs(w @ twist)
    return abs(w_act - w_ext), scale


def study_path(mech) -> np.ndarray:
    """The poses of the ``study`` circle of a bundled model's YAML."""
    study = mech.spec.study
    cx, cy, r = study["circle"]
    hold = paths.hold_values(mech.task, mech.pose(mech.q0))
    return paths.circle([cx, cy], r, int(study["samples"]), mech.task, hold=hold).poses


# ---------------------------------------------------------------------- 8-UPS Stewart
BASE_RADIUS, PLATFORM_RADIUS, HEIGHT = 0.5, 0.3, 0.6  # [m]


def stewart_anchors() -> tuple[np.ndarray, np.ndarray]:
    """Base anchors (world) and platform anchors (platform frame) of the YAML's comment."""
    base_deg = [10, -10, 100, 80, -170, 170, -80, -100]
    plat_deg = [35, -35, 125, 55, -145, 145, -55, -125]
    base = np.array(
        [
            [BASE_RADIUS * math.cos(math.radians(a)), BASE_RADIUS * math.sin(math.radians(a)), 0.0]
            for a in base_deg
        ]
    )
    plat = np.array(
        [
            [
                PLATFORM_RADIUS * math.cos(math.radians(a)),
                PLATFORM_RADIUS * math.sin(math.radians(a)),
                0.0,
            ]
            for a in plat_deg
        ]
    )
    return base, plat


def plucker_j(mech, q: np.ndarray) -> np.ndarray:
    """Classical 6-UPS statics: column i = [u_i; (a_i - p) x u_i] (unit leg directions)."""
    base, plat = stewart_anchors()
    m = mech.frame_placement(q, "platform")
    a = m.translation + plat @ m.rotation.T
    u = a - base
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    return np.vstack([u.T, np.cross(a - m.translation, u).T])


def stewart_poses(n: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack(
        [
            rng.uniform(-0.06, 0.06, n),
            rng.uniform(-0.06, 0.06, n),
            HEIGHT + rng.uniform(-0.06, 0.08, n),
            rng.uniform(-0.15, 0.15, (n, 3)),
        ]
    )


def test_stewart_structure(stewart):
    s = stewart
    assert (s.nq, s.nv) == (31, 30)
    assert s.analysis.constraint_rank == 24
    # a UPS leg has no idle spin (the universal joint blocks it): mobility = dof = 6
    assert (s.mobility, s.idle, s.dof, s.redundancy) == (6, 0, 6, 2)
    assert s.mobility == s.dof + s.idle
    assert s.idle_motions().shape == (30, 0)
    assert s.actuated == tuple(f"P{i}" for i in range(1, 9))
    assert s.task == ("x", "y", "z", "rx", "ry", "rz")
    assert s.wrench_components == ("fx", "fy", "fz", "mx", "my", "mz")
    assert np.abs(s.loop_residual(s.q0)).max() < 1e-10
    np.testing.assert_allclose(s.pose(s.q0), [0, 0, HEIGHT, 0, 0, 0], atol=1e-10)


def test_stewart_geometry_at_seed(stewart):
    """Anchors where the YAML says, every P<i> equal to its leg's length."""
    s = stewart
    base, plat = stewart_anchors()
    values = s.q_mapping(s.q0)
    for i in range(1, 9):
        tip = s.frame_placement(s.q0, f"leg{i}_tip").translation
        anchor = s.frame_placement(s.q0, f"plat_a{i}").translation
        u_centre = s.frame_placement(s.q0, f"U{i}a").translation
        np.testing.assert_allclose(tip, anchor, atol=1e-10)
        np.testing.assert_allclose(u_centre, base[i - 1], atol=1e-12)
        np.testing.assert_allclose(anchor, plat[i - 1] + [0, 0, HEIGHT], atol=1e-10)
        assert values[f"P{i}"] == pytest.approx(np.linalg.norm(anchor - u_centre), abs=1e-10)
        assert abs(values[f"U{i}a"]) < 1e-9 and abs(values[f"U{i}b"]) < 1e-9


def test_stewart_legs_well_conditioned(stewart):
    """No two leg lines collinear or coplanar-parallel; j of full rank, moderate condition."""
    j = stewart.actuation_matrix(stewart.q0)
    lines = j.T  # Plucker coordinates [u; m]
    for a in range(8):
        for b in range(a + 1, 8):
            assert np.linalg.norm(np.cross(lines[a, :3], lines[b, :3])) > 0.1
    scaled = j.copy()
    scaled[3:] /= PLATFORM_RADIUS  # moments per platform radius: comparable units
    s = np.linalg.svd(scaled, compute_uv=False)
    assert s[-1] > 0.2 and s[0] / s[-1] < 6


def test_stewart_j_equals_plucker_lines(stewart):
    q = stewart.q0
    count = 0
    for pose in stewart_poses(40):
        q = stewart.ik(pose, q)
        np.testing.assert_allclose(stewart.pose(q), pose, atol=1e-9)
        j = stewart.actuation_matrix(q)
        np.testing.assert_allclose(j, plucker_j(stewart, q), rtol=0, atol=1e-9)
        count += 1
    assert count == 40


def test_stewart_j_equals_reciprocal_screws(stewart):
    res = screw.check(stewart, "reciprocal", poses=stewart_poses(12, seed=2))
    assert res.skipped == 0 and len(res.errors) == 12
    assert res.max_rel_error < 1e-9


@pytest.mark.parametrize("k", [0, 5])
def test_stewart_j_matches_finite_differences(stewart, k):
    q = stewart.ik(stewart_poses(6, seed=3)[k])
    j = stewart.actuation_matrix(q)
    np.testing.assert_allclose(fd_twist_actuation(stewart, q), j, atol=1e-6 * np.abs(j).max())


def test_stewart_virtual_work_along_path(stewart):
    t = np.linspace(0, 1, 301)
    poses = np.column_stack(
        [
            0.04 * np.sin(2 * np.pi * t),
            0.03 * np.cos(2 * np.pi * t) - 0.03,
            HEIGHT + 0.03 * t,
            0.1 * np.sin(2 * np.pi * t),
            -0.08 * t,
            0.12 * np.sin(np.pi * t),
        ]
    )
    q_path = stewart.ik_path(poses)
    w = np.array([30.0, -20.0, -500.0, 4.0, -6.0, 10.0])  # [N, N·m]
    gap, scale = virtual_work_gap(stewart, q_path, w)
    assert gap < 1e-5 * scale


def test_stewart_track_matches_pointwise(stewart):
    poses = study_path(stewart)[::6]
    res = pk.kinematics.track(stewart, poses)
    assert not np.any(res.actuation.singular != "")
    for qk, jk in zip(res.q, res.j):
        np.testing.assert_allclose(jk, plucker_j(stewart, qk), atol=1e-9)


def test_stewart_forward_kinematics_round_trip(stewart):
    """Eight consistent leg lengths (or any six of them) give back the pose; eight that
    disagree are refused."""
    pose = np.array([0.03, -0.02, 0.62, 0.05, -0.04, 0.08])
    q = stewart.ik(pose)
    lengths = stewart.actuator_values(q)
    np.testing.assert_allclose(stewart.pose(stewart.fk(lengths)), pose, atol=1e-9)
    six = {f"P{i}": lengths[i - 1] for i in (1, 2, 3, 5, 6, 8)}
    np.testing.assert_allclose(stewart.pose(stewart.fk(six)), pose, atol=1e-9)
    bad = lengths.copy()
    bad[0] += 0.05  # [m]
    with pytest.raises(pk.KinematicsError, match="agree"):
        stewart.fk(bad)


def test_stewart_bad_input(stewart):
    with pytest.raises(pk.InputError, match="6 degrees of freedom"):
        pk.load(URDF / "stewart8.yaml", task=["x", "y", "z"])
    with pytest.raises(pk.ShapeError, match="6 values"):
        stewart.ik([0.0, 0.0, 0.6])
    with pytest.raises(pk.ShapeError, match="31 values"):
        stewart.actuation_matrix(np.zeros(30))
    with pytest.raises(pk.ShapeError, match="NaN"):
        stewart.actuation_matrix(np.full(31, np.nan))


# ---------------------------------------------------------------------- 4-RSS point delta
def delta_leg_forces(mech, q: np.ndarray) -> np.ndarray:
    """Closed-form j of a point R-S-S: leg k pushes the point along its forearm u_k, with
    unit torque at R_k giving the force u_k / (u_k . (a_k x (P - B_k))) (virtual power)."""
    p = mech.frame_placement(q, "ee").translation
    cols = []
    for k in range(1, 5):
        r = mech.frame_placement(q, f"R{k}")
        axis = r.rotation[:, 1]  # the joint frame's y axis
        elbow = mech.frame_placement(q, f"S{k}a").translation
        u = p - elbow
        u /= np.linalg.norm(u)
        cols.append(u / (u @ np.cross(axis, p - r.translation)))
    return np.column_stack(cols)


def delta_poses(n: int, seed: int = 4) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack(
        [
            rng.uniform(-0.08, 0.08, n),
            rng.uniform(-0.08, 0.08, n),
            -0.45 + rng.uniform(-0.06, 0.06, n),
        ]
    )


def test_delta_structure(delta):
    d = delta
    assert (d.nq, d.nv) == (19, 19)
    assert d.analysis.constraint_rank == 12
    assert (d.mobility, d.idle, d.dof, d.redundancy) == (7, 4, 3, 1)
    assert d.mobility == d.dof + d.idle
    assert d.actuated == ("R1", "R2", "R3", "R4")
    assert d.task == ("x", "y", "z")
    assert np.abs(d.loop_residual(d.q0)).max() < 1e-10
    np.testing.assert_allclose(d.pose(d.q0), [0, 0, -0.45], atol=1e-10)
    elbow_r, elbow_z = 0.2 + 0.25 * math.cos(math.radians(30)), -0.25 * math.sin(math.radians(30))
    fore = math.hypot(elbow_r, -0.45 - elbow_z)
    for k in range(1, 5):  # forearms of one length, upper arms at 30 deg
        elbow = d.frame_placement(d.q0, f"S{k}a").translation
        tip = d.frame_placement(d.q0, f"fore{k}_tip").translation
        base = d.frame_placement(d.q0, f"R{k}").translation
        assert np.linalg.norm(tip - elbow) == pytest.approx(fore, abs=1e-12)
        assert np.linalg.norm(elbow - base) == pytest.approx(0.25, abs=1e-12)
        assert np.linalg.norm(base[:2]) == pytest.approx(0.2, abs=1e-12)
        assert d.q_mapping(d.q0)[f"R{k}"] == pytest.approx(math.radians(30), abs=1e-9)


def test_delta_idle_motions_are_forearm_spins(delta):
    """The 4 idle motions: each forearm spins about its own axis, nothing else moves."""
    d = delta
    for q in (d.q0, d.ik([0.05, -0.03, -0.42])):
        idle = d.idle_motions(q)
        assert idle.shape == (19, 4)
        np.testing.assert_allclose(idle.T @ idle, np.eye(4), atol=1e-10)
        np.testing.assert_allclose(d.loop_jacobian(q) @ idle, 0, atol=1e-10)
        np.testing.assert_allclose(d.ee_jacobian(q) @ idle, 0, atol=1e-10)
        d.update(q)
        spins = []
        for k in range(1, 5):
            fid = d.model.getFrameId(f"fore{k}")
            jac = pin.getFrameJacobian(d.model, d.data, fid, pin.LOCAL_WORLD_ALIGNED)
            tip = pin.getFrameJacobian(
                d.model, d.data, d.model.getFrameId(f"fore{k}_tip"), pin.LOCAL_WORLD_ALIGNED
            )
            m = d.frame_placement(q, f"fore{k}")
            axis = m.rotation[:, 2]  # the forearm's own axis
            omega = jac[3:] @ idle  # (3, 4) the forearm's angular velocities
            np.testing.assert_allclose(np.cross(axis, omega.T), 0, atol=1e-10)
            np.testing.assert_allclose(tip[:3] @ idle, 0, atol=1e-10)
            spins.append(axis @ omega)
        assert np.linalg.matrix_rank(np.array(spins), tol=1e-8) == 4  # one spin per forearm
        for k in range(1, 5):  # upper arms and hub stay still
            arm = d.model.getFrameId(f"arm{k}")
            np.testing.assert_allclose(
                pin.getFrameJacobian(d.model, d.data, arm, pin.LOCAL_WORLD_ALIGNED) @ idle,
                0,
                atol=1e-10,
            )


def test_delta_j_closed_form_and_reciprocal(delta):
    q = delta.q0
    for pose in delta_poses(30):
        q = delta.ik(pose, q)
        j = delta.actuation_matrix(q)
        assert j.shape == (3, 4) and np.all(np.isfinite(j))
        np.testing.assert_allclose(j, delta_leg_forces(delta, q), atol=1e-9 * np.abs(j).max())
        np.testing.assert_allclose(
            screw.reciprocal_jacobian(delta, q), j, atol=1e-9 * np.abs(j).max()
        )
    res = screw.check(delta, "reciprocal", poses=delta_poses(8, seed=5))
    assert res.skipped == 0 and res.max_rel_error < 1e-9


@pytest.mark.parametrize("pose", [[0.0, 0.0, -0.45], [0.06, -0.04, -0.5], [-0.07, 0.05, -0.4]])
def test_delta_j_matches_finite_differences(delta, pose):
    q = delta.ik(pose)
    j = delta.actuation_matrix(q)
    np.testing.assert_allclose(fd_twist_actuation(delta, q), j, atol=1e-6 * np.abs(j).max())


def test_delta_virtual_work_along_study_path(delta):
    poses = study_path(delta)
    res = pk.kinematics.track(delta, poses)
    assert np.all(np.isfinite(res.j))
    # finer samples for the work sums
    t = np.linspace(0, 1, 301)
    fine = np.column_stack(
        [
            0.05 * np.cos(2 * np.pi * t),
            0.05 * np.sin(2 * np.pi * t),
            -0.45 + 0.04 * np.sin(4 * np.pi * t),
        ]
    )
    gap, scale = virtual_work_gap(delta, delta.ik_path(fine), np.array([3.0, -2.0, -20.0]))
    assert gap < 1e-5 * scale


def test_delta_forward_kinematics_round_trip(delta):
    pose = np.array([0.03, -0.02, -0.42])
    q = delta.ik(pose)
    angles = delta.actuator_values(q)
    np.testing.assert_allclose(delta.pose(delta.fk(angles)), pose, atol=1e-9)
    three = {f"R{k}": angles[k - 1] for k in (1, 2, 3)}
    np.testing.assert_allclose(delta.pose(delta.fk(three)), pose, atol=1e-9)


def test_delta_bad_input(delta):
    with pytest.raises(pk.InputError, match="cannot move task coordinate 'rz'"):
        pk.load(URDF / "delta4.yaml", task=["x", "y", "z", "rz"])
    with pytest.raises(pk.KinematicsError):  # beyond the reach of the arms
        delta.ik([0.0, 0.0, -1.2])
    with pytest.raises(pk.ShapeError, match="3 values"):
        delta.ik([0.0, 0.0])


# ---------------------------------------------------------------------- dual UR5
UR5 = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)


def test_dual_structure(dual):
    a = dual
    assert (a.nq, a.nv) == (19, 18)
    assert a.analysis.constraint_rank == 12
    assert (a.mobility, a.idle, a.dof, a.redundancy) == (6, 0, 6, 6)
    assert a.actuated == tuple(f"{s}_{n}" for s in ("left", "right") for n in UR5)
    assert a.actuation_matrix(a.q0).shape == (6, 12)
    assert np.abs(a.loop_residual(a.q0)).max() < 1e-10
    np.testing.assert_allclose(a.pose(a.q0), [0, 0, 0.45, 0, 0, 0], atol=1e-10)
    values = a.q_mapping(a.q0)
    for n in UR5:  # the half-turn symmetric seed: both arms alike
        assert values[f"left_{n}"] == pytest.approx(values[f"right_{n}"], abs=1e-9)
    # bases 0.8 m apart, facing each other
    left = a.frame_placement(a.q0, "left_base_link")
    right = a.frame_placement(a.q0, "right_base_link")
    np.testing.assert_allclose(left.translation, [-0.4, 0, 0], atol=1e-12)
    np.testing.assert_allclose(right.translation, [0.4, 0, 0], atol=1e-12)
    np.testing.assert_allclose(right.rotation, pin.rpy.rpyToMatrix(0, 0, math.pi), atol=1e-12)


def test_dual_urdf_keeps_example_robot_data_meshes():
    tool = _load_tool()
    text = (URDF / "dual_ur5.urdf").read_text()
    meshes = sorted(set(part.split('"')[0] for part in text.split('filename="')[1:]))
    assert meshes and all(
        m.startswith("package://example-robot-data/robots/ur_description/") for m in meshes
    )
    share = tool.example_robot_data_dir().parent.parent  # cmeel.prefix/share
    for m in meshes:
        assert (share / m[len("package://") :]).is_file(), m
    assert "<collision>" not in text and "<transmission" not in text


def test_dual_j_reciprocal_and_fd(dual):
    j = dual.actuation_matrix(dual.q0)
    np.testing.assert_allclose(
        screw.reciprocal_jacobian(dual, dual.q0), j, atol=1e-9 * np.abs(j).max()
    )
    q = dual.ik([0.02, -0.01, 0.47, 0.05, -0.04, 0.1])
    j = dual.actuation_matrix(q)
    np.testing.assert_allclose(screw.reciprocal_jacobian(dual, q), j, atol=1e-9 * np.abs(j).max())
    np.testing.assert_allclose(fd_twist_actuation(dual, q), j, atol=1e-6 * np.abs(j).max())


def test_dual_virtual_work_along_short_path(dual):
    t = np.linspace(0, 1, 201)
    poses = np.column_stack(
        [
            0.03 * np.sin(2 * np.pi * t),
            0.02 * t,
            0.45 + 0.02 * t,
            0.05 * np.sin(np.pi * t),
            -0.04 * t,
            0.06 * t,
        ]
    )
    q_path = dual.ik_path(poses)
    gap, scale = virtual_work_gap(dual, q_path, np.array([5.0, -3.0, -20.0, 0.5, 1.0, -0.8]))
    assert gap < 1e-5 * scale


def _mirror_wrench(w: np.ndarray) -> np.ndarray:
    """A wrench turned by the half turn about z: (-fx, -fy, fz, -mx, -my, mz)."""
    return w * np.array([-1, -1, 1, -1, -1, 1])


def test_dual_minnorm_shares_symmetrically(dual):
    """At the symmetric seed the pseudo-inverse shares a symmetric load equally and maps a
    half-turned load onto the other arm (pinv needs no distribution package)."""
    j = dual.actuation_matrix(dual.q0)
    w = np.array([0.0, 0.0, -20.0, 0.0, 0.0, 1.5])  # invariant under the half turn
    tau = np.linalg.pinv(j) @ w
    np.testing.assert_allclose(tau[:6], tau[6:], atol=1e-9 * np.abs(tau).max())
    w2 = np.array([4.0, -3.0, -20.0, 0.7, 0.2, 1.0])
    tau2 = np.linalg.pinv(j) @ w2
    tau3 = np.linalg.pinv(j) @ _mirror_wrench(w2)
    np.testing.assert_allclose(tau2[:6], tau3[6:], atol=1e-9 * np.abs(tau2).max())


def test_dual_minmax_load_sharing(dual):
    distribute = _distribute()
    if distribute is None:
        pytest.skip("pkmtorque.distribution.distribute (minmax, minnorm) not available yet")
    j = dual.actuation_matrix(dual.q0)
    w = np.array([0.0, 0.0, -20.0, 0.0, 0.0, 1.5])
    mm = distribute(j, w, "minmax")
    mn = distribute(j, w, "minnorm")
    assert mm.max_abs <= mn.max_abs * (1 + 1e-9)
    assert mm.residual < 1e-8 and mn.residual < 1e-8
    scale = float(np.abs(mm.tau).max())
    np.testing.assert_allclose(mm.tau[:6], mm.tau[6:], atol=1e-6 * scale)
    np.testing.assert_allclose(mn.tau[:6], mn.tau[6:], atol=1e-9 * scale)
    # along the study path: min-max never worse than min-norm
    res = pk.kinematics.track(dual, study_path(dual)[::4])
    wp = np.asarray(dual.spec.study["wrench"], dtype=float)
    peak_mm = distribute(res.j, wp, "minmax").max_abs
    peak_mn = distribute(res.j, wp, "minnorm").max_abs
    assert np.all(peak_mm <= peak_mn * (1 + 1e-9))


def test_dual_bad_input(dual):
    with pytest.raises(pk.ShapeError, match="6 values"):
        dual.ik([0.0, 0.0, 0.45])
    with pytest.raises(pk.InputError, match="3 task coordinates"):
        pk.load(URDF / "dual_ur5.yaml", task=["x", "y", "z"])


# ---------------------------------------------------------------------- all models
@pytest.mark.parametrize("name", ["stewart8", "delta4", "dual_ur5"])
def test_study_mapping_and_bundled_name(name):
    mech = pk.load(name)
    study = mech.spec.study
    assert {"circle", "samples", "wrench"} <= set(study)
    assert len(study["circle"]) == 3 and len(study["wrench"]) == len(mech.task)
    assert int(study["samples"]) >= 2


def test_generated_files_are_up_to_date():
    tool = _load_tool()
    for name, make in (("stewart8", tool.make_stewart8), ("delta4", tool.make_delta4)):
        urdf_text, yaml_text = make()
        assert (URDF / f"{name}.urdf").read_text() == urdf_text, name
        assert (URDF / f"{name}.yaml").read_text() == yaml_text, name
    assert (URDF / "dual_ur5.urdf").read_text() == tool.make_dual_ur5_urdf()
