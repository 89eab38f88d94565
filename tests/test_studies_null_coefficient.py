"""pkmtorque.studies.null_coefficient: the paper's Fig. 4 at one pose (c_profile)."""

from __future__ import annotations

import numpy as np
import pytest

import pkmtorque as pk
from pkmtorque import studies
from pkmtorque.distribution import distribute
from pkmtorque.errors import InputError, SingularityError


def test_c_profile_vertex_is_the_minmax_optimum(cases):
    for c in cases:
        st = c.study
        k = st.peak_sample["minmax"]
        prof = studies.c_profile(st.j[k], st.wrench_at(k))
        d = distribute(st.j[k], st.wrench_at(k), "minmax")
        assert prof.t_star == pytest.approx(d.max_abs, rel=1e-10)
        assert prof.t_star == pytest.approx(st.max_abs["minmax"], rel=1e-10)
        np.testing.assert_allclose(st.j[k] @ prof.tau_star, st.wrench_at(k), atol=1e-12)
        np.testing.assert_allclose(st.j[k] @ prof.tau_n, 0.0, atol=1e-12)
        assert prof.tau_p[-1] == 0.0 and prof.tau_n[-1] == 1.0
        assert prof.tau_star[-1] == pytest.approx(prof.c_star)  # c = the dropped effort
        assert len(prof.active) >= 2
        env = np.abs(prof.tau).max(axis=1)
        assert env.min() >= prof.t_star * (1 - 1e-12)  # no point of the range does better
        assert prof.c[0] < prof.c_star < prof.c[-1]


def test_c_profile_errors():
    j = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]])
    prof = studies.c_profile(j, [1.0, 0.0], drop=0)
    assert prof.drop == 0 and prof.tau_n[0] == 1.0
    with pytest.raises(InputError, match="only r = 1"):
        studies.c_profile(np.ones((2, 4)), [1.0, 0.0])
    with pytest.raises(InputError, match="only r = 1"):
        studies.c_profile(np.eye(2), [1.0, 0.0])
    with pytest.raises(SingularityError):
        studies.c_profile(np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 1.0]]), [1.0, 0.0])
    with pytest.raises(pk.ShapeError):
        studies.c_profile(j, [1.0, 0.0, 0.0])


def test_c_profile_vertex_is_the_nullspace_methods_own():
    """One vertex search: c_profile's optimum is distribute(..., "nullspace")'s."""
    rng = np.random.default_rng(4)
    for m in (2, 3, 6):
        for drop in range(m + 1):
            j, w = rng.normal(size=(m, m + 1)), rng.normal(size=m)
            prof = studies.c_profile(j, w, drop=drop)
            d = distribute(j, w, "nullspace", drop=drop)
            np.testing.assert_array_equal(prof.tau_star, d.tau)
            assert prof.t_star == d.max_abs
            assert prof.tau_p[drop] == 0.0 and prof.tau_n[drop] == 1.0
            np.testing.assert_allclose(j @ prof.tau_p, w, atol=1e-12)
            assert prof.t_star == pytest.approx(distribute(j, w).max_abs, rel=1e-9)


def test_c_profile_restates_a_singular_square_sub_matrix():
    j = np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 1.0]])
    with pytest.raises(SingularityError) as exc:
        studies.c_profile(j, [1.0, 0.0])
    assert exc.value.kind == "square"
    assert str(exc.value).startswith(
        "c profile: the square sub-matrix without actuator 2 is singular"
    )
    assert studies.c_profile(j, [1.0, 0.0], drop=0).t_star > 0  # another drop is regular
