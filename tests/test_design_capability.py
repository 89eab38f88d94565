"""The available wrench set (pkmtorque.design.capability) against LP oracles (scipy.linprog,
HiGHS), pycapacity's hyperplane shifting method and force polytope, a convex hull, and the
screw-theory actuation matrices of the 2-RRR."""

from __future__ import annotations

import itertools
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

import pkmtorque as pk
from pkmtorque import screw
from pkmtorque.design import capability
from pkmtorque.errors import InputError, ShapeError, SingularityError

EXAMPLES = int(os.environ.get("PKMTORQUE_EXAMPLES", "60"))
SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
_TIGHT = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}


# ------------------------------------------------------------------------------ LP oracles
def lp_inside(j, lo, hi, w) -> bool:
    """Is w = j tau for some lo <= tau <= hi?"""
    res = linprog(
        np.zeros(j.shape[1]),
        A_eq=j,
        b_eq=w,
        bounds=list(zip(lo, hi)),
        method="highs",
        options=_TIGHT,
    )
    return res.status == 0


def lp_max_along(j, lo, hi, o, d) -> float | None:
    """max s >= 0 s.t. j tau = o + s d, lo <= tau <= hi (None: o itself is outside)."""
    m, n = j.shape
    if not lp_inside(j, lo, hi, o):
        return None
    res = linprog(
        np.r_[np.zeros(n), -1.0],
        A_eq=np.c_[j, -d],
        b_eq=o,
        bounds=list(zip(lo, hi)) + [(0, None)],
        method="highs",
        options=_TIGHT,
    )
    return -res.fun if res.status == 0 else None


def lp_support(j, lo, hi, u) -> float:
    """max u . j tau over the box."""
    res = linprog(-(u @ j), bounds=list(zip(lo, hi)), method="highs", options=_TIGHT)
    return -res.fun


@st.composite
def zonotopes(draw, m_max: int = 4, degenerate: bool | None = None):
    m = draw(st.integers(1, m_max))
    n = m + draw(st.integers(0, 3))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if degenerate is None:
        degenerate = draw(st.booleans())
    if degenerate:  # repeated and parallel columns, zeros: merged facets
        j = rng.integers(-2, 3, size=(m, n)).astype(float)
        if n > 1 and draw(st.booleans()):
            a, b = rng.choice(n, 2, replace=False)
            j[:, b] = 2.0 * j[:, a]
    else:
        j = rng.normal(size=(m, n))
    assume(np.linalg.matrix_rank(j) == m and np.linalg.cond(j) < 1e4)
    lo = rng.uniform(-2.0, 0.5, n)
    hi = lo + rng.uniform(0.1, 2.0, n)
    tau0 = lo + rng.uniform(0, 1, n) * (hi - lo)
    offset = j @ tau0 if draw(st.booleans()) else None
    return j, lo, hi, offset, rng


# ------------------------------------------------------------------------------ properties
@SETTINGS
@given(zonotopes())
def test_facets_are_exact(z):
    j, lo, hi, _, rng = z
    cap = capability(j, lo, hi)
    hh, b = cap.facets
    assert np.allclose(np.linalg.norm(hh, axis=1), 1.0)
    # every row supports the set: its offset is the LP maximum along it (valid and tight)
    for row, bk in zip(hh, b):
        assert lp_support(j, lo, hi, row) == pytest.approx(bk, abs=1e-8 * (1 + abs(bk)))
    # each facet once: no two rows parallel with the same sign
    gram = hh @ hh.T
    np.fill_diagonal(gram, 0.0)
    assert gram.max(initial=-1.0) < 1.0 - 1e-9
    # complete: H w <= b exactly where an LP finds efforts, on points near the boundary too
    for _ in range(12):
        w = j @ (lo + rng.uniform(-0.2, 1.2, len(lo)) * (hi - lo))
        margin = np.min(b - hh @ w)
        if abs(margin) < 1e-6:
            continue
        assert cap.contains(w) == lp_inside(j, lo, hi, w) == (margin > 0)


@SETTINGS
@given(zonotopes())
def test_max_along_equals_the_lp(z):
    j, lo, hi, offset, rng = z
    cap = capability(j, lo, hi, offset)
    o = np.zeros(j.shape[0]) if offset is None else offset
    dirs = rng.normal(size=(4, j.shape[0]))
    s = cap.max_along(dirs)
    assert s.shape == (4,)
    for d, sk in zip(dirs, s):
        ref = lp_max_along(j, lo, hi, o, d)
        if ref is None:  # the offset itself is outside
            assert np.isnan(sk) and not cap.holds_offset
        else:
            assert cap.holds_offset
            assert sk == pytest.approx(ref, rel=1e-7, abs=1e-8)
    assert cap.max_along(dirs[0]) == pytest.approx(s[0], nan_ok=True)


@SETTINGS
@given(zonotopes(), st.data())
def test_radius_is_the_largest_ball_of_the_subspace(z, data):
    j, lo, hi, offset, rng = z
    m = j.shape[0]
    rows = sorted(data.draw(st.sets(st.integers(0, m - 1), min_size=1, max_size=m)))
    cap = capability(j, lo, hi, offset)
    r, direction = cap.radius(rows)
    o = np.zeros(m) if offset is None else offset
    if not cap.holds_offset:
        assert np.isnan(r)
        return
    assert r >= 0
    assert np.allclose(np.delete(direction, rows), 0.0)
    assert np.linalg.norm(direction) == pytest.approx(1.0)
    # reached along the weakest direction...
    assert lp_max_along(j, lo, hi, o, direction) == pytest.approx(r, rel=1e-7, abs=1e-8)
    # ... and no other unit direction of the subspace is shorter
    for _ in range(10):
        u = np.zeros(m)
        u[rows] = rng.normal(size=len(rows))
        u /= np.linalg.norm(u)
        assert lp_max_along(j, lo, hi, o, u) >= r * (1 - 1e-7) - 1e-8


@SETTINGS
@given(zonotopes(m_max=3))
def test_vertices_span_the_zonotope(z):
    j, lo, hi, _, _ = z
    cap = capability(j, lo, hi)
    v = cap.vertices
    hh, b = cap.facets
    assert np.all(hh @ v.T <= b[:, None] + 1e-9 * (1 + np.abs(b)[:, None]))
    m, n = j.shape
    if m == 1:
        assert v[:, 0] == pytest.approx(
            [lp_support(j, lo, hi, -np.ones(1)) * -1, lp_support(j, lo, hi, np.ones(1))]
        )
        return
    assert ConvexHull(v).volume == pytest.approx(cap.volume, rel=1e-9)
    # every vertex is a vertex: the LP optimum along a direction that singles it out
    for k in range(len(v)):
        u = v[k] - v.mean(axis=0)
        assert lp_support(j, lo, hi, u) >= u @ v[k] - 1e-9 * (1 + np.abs(u @ v[k]))
    if cap.m == 2:  # a convex polygon, counter-clockwise
        e = np.diff(np.vstack([v, v[:1]]), axis=0)
        assert np.all(e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1) > 0)


def test_vertex_count_in_general_position():
    rng = np.random.default_rng(3)
    for m, n in [(2, 5), (3, 4), (3, 6)]:
        cap = capability(rng.normal(size=(m, n)), -1, 1)
        expected = 2 * sum(math.comb(n - 1, i) for i in range(m))
        assert len(cap.vertices) == expected
        assert len(cap.facets[1]) == 2 * math.comb(n, m - 1)


def test_batched_equals_one_at_a_time():
    rng = np.random.default_rng(7)
    j = rng.normal(size=(6, 3, 5))
    j[2, :, 4] = j[2, :, 0]  # a merged facet in one sample
    off = rng.normal(size=(6, 3)) * 0.1
    cap = capability(j, -1.0, 2.0, off, components=("fx", "fy", "mz"))
    hh, b = cap.facets
    d = rng.normal(size=(2, 3))
    for k in range(6):
        one = capability(j[k], -1.0, 2.0, off[k], components=("fx", "fy", "mz"))
        h1, b1 = one.facets
        keep = np.isfinite(b[k])
        assert np.allclose(hh[k][keep], h1) and np.allclose(b[k][keep], b1)
        assert cap.max_along(d)[k] == pytest.approx(one.max_along(d))
        assert cap.force_radius[k] == pytest.approx(one.force_radius)
        assert cap.moment_radius[k] == pytest.approx(one.moment_radius)
        assert cap[k].volume == pytest.approx(one.volume)
        assert len(cap.vertices[k]) == len(one.vertices)
    # the rows that are not facets hold for every w
    assert np.all(hh[~np.isfinite(b)] == 0.0)


def test_pycapacity_hyperplane_shifting_gives_the_same_facets():
    from pycapacity.algorithms import hyper_plane_shift_method

    rng = np.random.default_rng(11)
    for m, n in [(2, 3), (3, 4), (3, 5), (4, 6), (6, 8)]:
        j = rng.normal(size=(m, n))
        lo, hi = -rng.uniform(0.5, 2, n), rng.uniform(0.5, 2, n)
        hh, b = capability(j, lo, hi).facets
        hp, dp = hyper_plane_shift_method(j, lo, hi)
        hp, dp = np.asarray(hp, float), np.asarray(dp, float).ravel()
        scale = np.linalg.norm(hp, axis=1)
        theirs = np.c_[hp / scale[:, None], dp / scale]
        ours = np.c_[hh, b]
        # the same set of (normal, offset) rows, each of ours among theirs and back
        dist = np.linalg.norm(ours[:, None] - theirs[None], axis=2)
        assert dist.min(axis=1).max() < 1e-9
        assert dist.min(axis=0).max() < 1e-9


def test_pycapacity_force_polytope_of_a_square_actuation_matrix():
    # tau = J^T f (a serial robot) is w = j tau with j = J^-T: the same set
    from pycapacity.robot import force_polytope

    rng = np.random.default_rng(5)
    j = rng.normal(size=(3, 3))
    lo, hi = -np.array([1.0, 2.0, 0.5]), np.array([1.5, 1.0, 0.5])
    poly = force_polytope(np.linalg.inv(j).T, hi, lo)
    theirs = np.asarray(poly.vertices).T
    ours = capability(j, lo, hi).vertices
    assert len(ours) == len(theirs) == 8
    assert np.linalg.norm(ours[:, None] - theirs[None], axis=2).min(axis=1).max() < 1e-9


def test_radius_on_the_2rrr_against_screw_theory_references():
    """The force radius from the library's j equals the one from the paper's Table I j and
    from the reciprocal-screw j, and the load it holds matches the distribution."""
    mech = pk.load("2rrr")
    lo, hi = np.full(4, -0.3), np.full(4, 0.3)
    w = np.array([-1.0, -1.0, 0.0])
    for pose in ([0.08, 0.26, 0.1], [0.02, 0.2, -0.2], [0.12, 0.3, 0.0]):
        q = mech.ik(pose)
        j = mech.actuation_matrix(q)
        caps = [
            capability(x, lo, hi, w, components=mech.wrench_components)
            for x in (j, screw.choi_2rrr_from_q(mech, q), screw.reciprocal_jacobian(mech, q))
        ]
        for c in caps[1:]:
            assert c.force_radius == pytest.approx(caps[0].force_radius, rel=1e-8)
            assert c.moment_radius == pytest.approx(caps[0].moment_radius, rel=1e-8)
        # held exactly where the min-max peak is within the bounds
        d = pk.distribute(j, w)
        assert caps[0].holds_offset == (d.max_abs <= 0.3)
        # the largest uniform bound scale: max_along the load from zero is 0.3 / t*
        zero = capability(j, lo, hi)
        assert zero.max_along(w) == pytest.approx(0.3 / d.max_abs, rel=1e-9)


# ------------------------------------------------------------------------------ edge cases
def test_one_and_two_dimensional_sets():
    cap = capability(np.array([[2.0, -1.0]]), [-1, 0], [1, 3], components=("fx",))
    assert cap.vertices[:, 0] == pytest.approx([-5.0, 2.0])
    assert cap.force_radius == pytest.approx(2.0)  # offset 0: 2 up, 5 down
    assert cap.max_along([1.0]) == pytest.approx(2.0)
    assert cap.max_along([-1.0]) == pytest.approx(5.0)
    sq = capability(np.eye(2), -1, 1, components=("fx", "fy"))
    assert sorted(map(tuple, np.round(sq.vertices, 12))) == [(-1, -1), (-1, 1), (1, -1), (1, 1)]
    assert sq.force_radius == pytest.approx(1.0)
    assert np.isnan(sq.moment_radius)  # no moment component


def test_offset_outside_and_on_the_boundary():
    cap = capability(np.eye(2), -1, 1, [2.0, 0.0])
    assert not cap.holds_offset
    assert np.isnan(cap.max_along([1.0, 0.0]))
    assert np.isnan(cap.radius([0, 1])[0])
    edge = capability(np.eye(2), -1, 1, [1.0, 0.0])
    assert edge.holds_offset
    assert edge.max_along([1.0, 0.0]) == 0.0
    assert edge.max_along([-1.0, 0.0]) == pytest.approx(2.0)
    assert edge.radius([0, 1])[0] == 0.0
    assert edge.max_along([0.0, 0.0]) == np.inf


def test_rank_deficient_j_is_flagged():
    j = np.array([[1.0, 2.0], [2.0, 4.0]])
    cap = capability(j, -1, 1)
    assert not cap.regular
    with pytest.raises(SingularityError):
        cap.facets  # noqa: B018
    assert np.isnan(cap.max_along([1.0, 0.0]))
    assert cap.vertices.shape == (0, 2)
    batch = capability(np.stack([j, np.eye(2)]), -1, 1)
    assert list(batch.regular) == [False, True]
    hh, b = batch.facets
    assert np.isnan(b[0]).all() and np.isfinite(hb := b[1][np.isfinite(b[1])]).all() and hb.size
    # a zero-width actuator adds nothing: the set is flat although j has full rank
    assert not capability(np.eye(2), [-1, 0], [1, 0]).regular


def test_input_errors_name_the_parameter():
    j = np.eye(2)
    cases = [
        (lambda: capability(j, -np.inf, 1), InputError, "lower"),
        (lambda: capability(j, -1, [1, np.inf]), InputError, "upper"),
        (lambda: capability(j, [1, 1], [0, 2]), InputError, "lower"),
        (lambda: capability(j, -1, [1, 2, 3]), ShapeError, "upper"),
        (lambda: capability(np.ones(3), -1, 1), ShapeError, "j"),
        (lambda: capability([[np.nan, 1], [0, 1]], -1, 1), ShapeError, "j"),
        (lambda: capability(j, -1, 1, [0, 0, 0]), ShapeError, "offset"),
        (lambda: capability(j, -1, 1, components=("fx", "qq")), InputError, "components"),
        (lambda: capability(j, -1, 1, components=("fx", "fx")), InputError, "components"),
        (lambda: capability(j, -1, 1, components=("fx",)), ShapeError, "components"),
        (lambda: capability(j, -1, 1).force_radius, InputError, "components"),
        (lambda: capability(j, -1, 1).max_along([1, 2, 3]), ShapeError, "directions"),
        (lambda: capability(np.eye(4), -1, 1).vertices, InputError, "vertices"),
        (lambda: capability(j, -1, 1).faces(), InputError, "faces"),
    ]
    for fn, cls, key in cases:
        with pytest.raises(cls) as info:
            fn()
        assert info.value.key == key, (key, str(info.value))
    err = pytest.raises(InputError, capability, j, -1, 1, components=("fx", "qq")).value
    assert "fx" in err.valid and "mz" in err.valid


def test_faces_close_the_polytope():
    rng = np.random.default_rng(2)
    j = rng.normal(size=(3, 5))
    j[:, 4] = -j[:, 0]  # parallel generators: merged facets with more edges
    cap = capability(j, -1, 1)
    faces = cap.faces()
    hh, b = cap.facets
    assert len(faces) == len(b)
    for poly, n, bk in zip(faces, hh, b):
        assert np.allclose(poly @ n, bk)  # on its facet
        assert len(poly) >= 4  # parallelograms at least (zonotope faces are centrally symmetric)
    assert len(set(map(tuple, np.round(np.concatenate(faces), 9)))) == len(cap.vertices)


def test_subset_count_matches_combinations():
    j = np.random.default_rng(0).normal(size=(4, 7))
    cap = capability(j, -1, 1)
    assert cap.normals.shape == (len(list(itertools.combinations(range(7), 3))), 4)


def test_exported_lazily_at_the_top_level():
    from pkmtorque import design

    assert pk.capability is design.capability and pk.Capability is design.Capability
    assert pk.workspace is design.workspace and pk.WorkspaceMap is design.WorkspaceMap
