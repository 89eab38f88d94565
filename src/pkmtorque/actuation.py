"""The actuation matrix ``j`` (``w = j @ tau``) from the loop and task Jacobians.

From the loop Jacobian ``J_c`` (its null space basis ``G``: the velocities that keep every loop
closed), the task rows ``J_e`` of the end-effector Jacobians (LOCAL_WORLD_ALIGNED: twist at the
end-effector origin, world axes) and the selection ``S`` of actuated velocities::

    v = G z,  t = J_e G z  =>  z = (J_e G)^+ t,  qdot_act = S G (J_e G)^+ t
    tau . qdot_act = w . t  =>  j = (S G (J_e G)^+)^T

Idle motions (in ``G`` but moving neither a task coordinate nor an actuator, such as a rod
spinning between two spherical joints) fall in the null space of ``J_e G`` and are removed by
the pseudo-inverse; they never reach ``j``.

Two routes, vectorised over N configurations, give the same ``j``: the SVD route (general; it
tells constraint singularities apart) and the square route (one batched solve of the square
system ``[J_c rows; J_e]``, where there are no idle motions; several times faster).
Singularities are told apart and flagged, never silently wrong: ``task`` (``J_e G``
rank-deficient), ``actuation`` (``j`` rank-deficient), ``constraint`` (``J_c`` changes rank).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .errors import InputError, SingularityError

__all__ = [
    "Actuation",
    "ActuationSolver",
    "null_space",
    "rows_of",
    "independent_rows",
    "singular_extremes",
    "square_rows",
    "singularity_error",
    "ROUTES",
]

#: the routes of :meth:`ActuationSolver.__call__`
ROUTES = ("auto", "svd", "square")


@dataclass
class Actuation:
    """The actuation matrix at one or N configurations, with its conditioning.

    Attributes:
        j: (m, n) or (N, m, n): w = j @ tau (NaN where ``singular`` is set).
        sigma_min: smallest singular value of j (or (N,)).
        sigma_task: smallest singular value of J_e G (or (N,)).
        singular: ``""`` where regular, else ``"task"`` (the end-effector loses a direction),
            ``"actuation"`` (the actuators lose control of one) or ``"constraint"`` (the loop
            Jacobian changes rank); an array of str for a batch.
    """

    j: np.ndarray
    sigma_min: np.ndarray | float
    sigma_task: np.ndarray | float
    singular: np.ndarray | str

    def sample(self, k: int) -> Actuation:
        """The k-th configuration of a batch, unbatched."""
        return Actuation(
            self.j[k], float(self.sigma_min[k]), float(self.sigma_task[k]), str(self.singular[k])
        )


def null_space(a: np.ndarray, tol: float) -> tuple[np.ndarray, int, np.ndarray]:
    """Orthonormal basis of null(a), the rank, and the singular values (SVD, relative tol)."""
    n = a.shape[1]
    if a.shape[0] == 0:
        return np.eye(n), 0, np.zeros(0)
    _, s, vt = np.linalg.svd(a)
    scale = max(1.0, s[0]) if s.size else 1.0
    rank = int(np.sum(s > tol * scale))
    return vt[rank:].T.copy(), rank, s


def independent_rows(a: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Rows of ``a`` (k, nv) of full row rank spanning its row space, picked by a QR with
    column pivoting of ``a^T`` (sorted).

    A planar mechanism's point loops give identically zero rows: this is how they go.
    """
    if a.shape[0] == 0:
        return np.zeros(0, int)
    _, r, piv = scipy.linalg.qr(a.T, pivoting=True, mode="economic")
    d = np.abs(np.diag(r))
    rank = int(np.sum(d > tol * max(1.0, d[0]))) if d.size else 0
    return np.sort(piv[:rank])


def square_rows(a: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Rows of ``a`` (k, nv) forming a nonsingular square system (:func:`independent_rows`);
    empty when ``a`` has rank below nv (idle motions, say)."""
    rows = independent_rows(a, tol)
    return rows if rows.size == a.shape[1] else np.zeros(0, int)


def singularity_error(
    kind: str, sigma_min: float, sigma_task: float, index: int | None = None, name: str = ""
) -> SingularityError:
    """A SingularityError with the standard wording for a flag from :class:`Actuation`."""
    at = f" at sample {index}" if index is not None else ""
    fields = {"location": name or None}
    if kind == "task":
        return SingularityError(
            f"singular configuration{at}: the end-effector loses a direction "
            f"(J_e G rank-deficient, sigma_min = {sigma_task:.3g})",
            "task",
            sigma_task,
            index,
            **fields,
        )
    if kind == "actuation":
        return SingularityError(
            f"singular configuration{at}: the actuators lose control of a "
            f"direction (j rank-deficient, sigma_min = {sigma_min:.3g})",
            "actuation",
            sigma_min,
            index,
            **fields,
        )
    return SingularityError(
        f"constraint singularity{at}: the loop Jacobian changes rank",
        "constraint",
        0.0,
        index,
        **fields,
    )


class ActuationSolver:
    """j from stacked loop and task Jacobians, for one mechanism's structure.

    Routes: ``svd`` (null space of J_c by SVD, pseudo-inverse of J_e G: general, tells the
    kinds of singularity apart) and the system route ``B = A^+ [0; I]`` on the rows ``rows``
    of ``A = [J_c; J_e]`` that are independent at the reference configuration: B spans the
    loop-closing velocities of least norm with ``J_e B = I``, so ``j = (S B)^T`` (the same j:
    ``G (J_e G)^+`` is that least-norm map), and the singular values of J_e G are those of
    ``(B^T B)^(-1/2)``. Square where there are no idle motions (one solve), least-norm per block
    otherwise; solved block by block (:class:`~pkmtorque.kinematics.blocks.BlockSolver`) where
    the sparsity allows. Samples the system route finds singular are classified by the SVD route.

    Args:
        nv: velocity dimension.
        nc: number of loop equations.
        actuator_dofs: the velocity indices of the actuated joints (order of j's columns).
        constraint_rank: the rank of the loop Jacobian at the reference configuration.
        rows: independent rows of ``[J_c; J_e]`` there, every task row among them (else
            empty: the system route is unavailable).
        rank_tol: relative tolerance on singular values for the constraint rank.
        singular_tol: relative smallest singular value below which j or J_e G is singular.
        solver: a block solver for ``A[rows]`` (``None``: dense solves).
    """

    def __init__(
        self,
        *,
        nv: int,
        nc: int,
        actuator_dofs: np.ndarray,
        constraint_rank: int,
        rows: np.ndarray,
        rank_tol: float,
        singular_tol: float,
        solver=None,
    ):
        self.nv, self.nc = nv, nc
        self.actuator_dofs = np.asarray(actuator_dofs, dtype=int)
        self.constraint_rank = constraint_rank
        self.rows = np.asarray(rows, dtype=int)
        self.rank_tol, self.singular_tol = rank_tol, singular_tol
        self.solver = solver

    @property
    def has_square_route(self) -> bool:
        """Whether the system is square (no idle motions): the ``square`` route."""
        return self.rows.size == self.nv

    def __call__(self, jc: np.ndarray, je: np.ndarray, route: str = "auto") -> Actuation:
        """j for (N, nc, nv) loop and (N, m, nv) task Jacobians.

        Args:
            jc: loop Jacobians.
            je: task rows of the end-effector Jacobians (twists).
            route: ``"svd"``, ``"square"`` (no idle motions only) or ``"auto"`` (the system
                route where it applies).
        """
        if route not in ROUTES:
            raise InputError(
                f"unknown '{route}' (valid: {', '.join(ROUTES)})", key="route", value=route
            )
        if route == "square" and not self.has_square_route:
            raise InputError(
                "route 'square' needs a square system: this mechanism has idle "
                "motions or dependent task rows",
                key="route",
            )
        if route == "svd" or not self.rows.size:
            return self._svd(jc, je)
        act = self._system(jc, je)
        bad = np.flatnonzero(act.singular != "")
        if bad.size and not self.has_square_route:
            # the SVD route tells the kinds apart (a rank change of J_c, of J_e G, of j)
            sub = self._svd(jc[bad], je[bad])
            act.j[bad], act.singular[bad] = sub.j, sub.singular
            act.sigma_min[bad], act.sigma_task[bad] = sub.sigma_min, sub.sigma_task
        return act

    def _svd(self, jc: np.ndarray, je: np.ndarray) -> Actuation:
        n_samples = jc.shape[0]
        rank = self.constraint_rank
        flags = np.full(n_samples, "", dtype=object)
        if self.nc:
            _, s, vt = np.linalg.svd(jc)
            g = np.swapaxes(vt[:, rank:, :], 1, 2)
            scale = np.maximum(1.0, s[:, 0])
            lost = s[:, rank - 1] <= self.rank_tol * scale if rank else np.zeros(n_samples, bool)
            gained = (
                s[:, rank] > self.rank_tol * scale
                if s.shape[1] > rank
                else np.zeros(n_samples, bool)
            )
            flags[lost | gained] = "constraint"
        else:
            g = np.broadcast_to(np.eye(self.nv), (n_samples, self.nv, self.nv))
        jeg = je @ g
        u, s2, vt2 = np.linalg.svd(jeg, full_matrices=False)
        m = je.shape[1]
        sigma_task = s2[:, m - 1] if s2.shape[1] >= m else np.zeros(n_samples)
        task_bad = sigma_task <= self.singular_tol * np.maximum(s2[:, 0], 1e-300)
        with np.errstate(divide="ignore", invalid="ignore"):
            pinv = np.swapaxes(vt2, 1, 2) @ (np.swapaxes(u, 1, 2) / s2[:, :, None])
        j = np.swapaxes(g[:, self.actuator_dofs, :] @ pinv, 1, 2)
        sj = np.linalg.svd(np.where(np.isfinite(j), j, 0.0), compute_uv=False)
        sigma_min = sj[:, -1] if sj.shape[1] >= m else np.zeros(n_samples)
        act_bad = sigma_min <= self.singular_tol * np.maximum(sj[:, 0], 1e-300)
        flags[(flags == "") & task_bad] = "task"
        flags[(flags == "") & act_bad] = "actuation"
        j = np.array(j)
        j[flags != ""] = np.nan
        return Actuation(j, sigma_min, sigma_task, flags.astype(str))

    def velocity_map(self, jc: np.ndarray, je: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``B = A^+ [0; I]`` (N, nv, m): the loop-closing velocities of least norm with
        ``J_e B = I`` (``G (J_e G)^+``), and which samples are regular (N,) (elsewhere B is 0).

        ``j = (S B)^T``; and ``B^T h`` is the task wrench that balances generalised forces h
        along the loop-closing velocities (``(J_e G)^+T G^T h``, the dynamics' projection).

        Raises:
            InputError: the system route is unavailable (no independent rows).
        """
        rows = self.rows
        if not rows.size:
            raise InputError("no independent system rows: the velocity map needs them", key="rows")
        a = rows_of(np.concatenate([jc, je], axis=1), rows)
        n, m = a.shape[0], je.shape[1]
        rhs = np.zeros((len(rows), m))
        task_rows = np.flatnonzero(rows >= self.nc)
        rhs[task_rows, rows[task_rows] - self.nc] = 1.0
        rhs = np.broadcast_to(rhs, (n,) + rhs.shape)
        with np.errstate(all="ignore"):
            ok = np.ones(n, bool)
            try:
                b = self._solve(a, rhs)
            except np.linalg.LinAlgError:  # an exactly singular sample: set it aside
                ok = _regular(a, self.has_square_route)
                b = np.full((n, self.nv, m), np.nan)
                if ok.any():
                    b[ok] = self._solve(a[ok], rhs[ok])
            ok &= np.isfinite(b).all(axis=(1, 2))
        return np.where(ok[:, None, None], b, 0.0), ok

    def balance(self, jc: np.ndarray, je: np.ndarray, h: np.ndarray) -> np.ndarray:
        """``B^T h`` (N, m) (see :meth:`velocity_map`): the task wrench that balances the
        generalised forces h (N, nv) along the loop-closing velocities. Without idle
        motions one transposed solve, ``A^T y = h``, whose task entries are the answer; NaN
        at singular samples.
        """
        if not self.has_square_route:
            b, ok = self.velocity_map(jc, je)
            out = (np.swapaxes(b, 1, 2) @ h[..., None])[..., 0]
            out[~ok] = np.nan
            return out
        return self.balance_system(np.concatenate([jc, je], axis=1), h)

    def balance_system(self, system: np.ndarray, h: np.ndarray) -> np.ndarray:
        """:meth:`balance` for the stacked ``[J_c; J_e]`` (N, nc + m, nv) (no copy of it
        where every row is independent)."""
        if not self.has_square_route:
            return self.balance(system[:, : self.nc], system[:, self.nc :], h)
        rows = self.rows
        a = rows_of(system, rows)
        task = np.flatnonzero(rows >= self.nc)
        order = np.argsort(rows[task] - self.nc)  # (task rows in task order)
        with np.errstate(all="ignore"):
            try:
                if self.solver is not None and self.solver.square:
                    y = self.solver.solve_transposed(a, h)
                else:
                    y = np.linalg.solve(np.swapaxes(a, 1, 2), h[..., None])[..., 0]
            except np.linalg.LinAlgError:  # an exactly singular sample: NaN there
                ok = _regular(a, True)
                y = np.full(h.shape[:1] + (len(rows),), np.nan)
                if ok.any():
                    at = np.swapaxes(a[ok], 1, 2)
                    y[ok] = np.linalg.solve(at, h[ok][..., None])[..., 0]
        return y[:, task[order]]

    def _system(self, jc: np.ndarray, je: np.ndarray) -> Actuation:
        """j from B = A^+ [0; I] on the independent rows (see the class docstring)."""
        n = jc.shape[0]
        flags = np.full(n, "", dtype=object)
        b, ok = self.velocity_map(jc, je)
        with np.errstate(all="ignore"):
            j = np.swapaxes(b[:, self.actuator_dofs, :], 1, 2)
            lam_b = np.linalg.eigvalsh(np.swapaxes(b, 1, 2) @ b)
            sigma_task = np.where(ok, 1.0 / np.sqrt(lam_b[:, -1]), 0.0)
            sigma_task_max = 1.0 / np.sqrt(np.maximum(lam_b[:, 0], 1e-300))
            sigma_min, sigma_max = singular_extremes(j)
        flags[(sigma_task <= self.singular_tol * sigma_task_max) | ~ok] = "task"
        flags[(flags == "") & (sigma_min <= self.singular_tol * sigma_max)] = "actuation"
        if not self.has_square_route and self.nc:
            # a dependent loop row that became independent: J_c gained rank
            gap = np.abs(jc @ b).max(axis=(1, 2))
            scale = np.abs(jc).max(axis=(1, 2)) * np.abs(b).max(axis=(1, 2))
            flags[(flags == "") & (gap > 1e-8 * np.maximum(scale, 1e-300))] = "constraint"
        j = np.array(j)
        j[flags != ""] = np.nan
        return Actuation(j, sigma_min, np.where(ok, sigma_task, 0.0), flags.astype(str))

    def _solve(self, a: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        if self.solver is not None:
            return self.solver.solve(a, rhs)
        if self.has_square_route:
            return np.linalg.solve(a, rhs)
        at = np.swapaxes(a, 1, 2)
        return at @ np.linalg.solve(a @ at, rhs)


def rows_of(a: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``a[:, rows]`` for stacked (N, r, c) ``a``: ``a`` itself (no copy) where ``rows`` are all
    its rows in order."""
    if rows.size == a.shape[1] and np.array_equal(rows, np.arange(rows.size)):
        return a
    return a[:, rows]


def singular_extremes(j: np.ndarray, refine: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """The smallest and largest singular values of stacked (N, m, n) matrices, m <= n.

    From the eigenvalues of ``j j^T`` (several times cheaper than an SVD), which carry
    ``sigma_min`` to a relative accuracy of about ``eps (sigma_max / sigma_min)^2``: where the
    ratio falls below ``refine`` (1e-10 relative at worst) the SVD of j itself decides, so
    that a rank-deficient j comes out below any singularity threshold.
    """
    lam = np.linalg.eigvalsh(j @ np.swapaxes(j, -1, -2))
    sigma_max = np.sqrt(np.maximum(lam[:, -1], 0.0))
    sigma_min = np.sqrt(np.maximum(lam[:, 0], 0.0))
    low = np.flatnonzero(~(sigma_min > refine * sigma_max))
    if low.size:
        sv = np.linalg.svd(j[low], compute_uv=False)
        sigma_min[low], sigma_max[low] = sv[:, -1], sv[:, 0]
    return sigma_min, sigma_max


def _regular(a: np.ndarray, square: bool) -> np.ndarray:
    """Samples whose system has full row rank (exactly: a nonzero determinant)."""
    if square:
        return np.abs(np.linalg.det(a)) > 0
    return np.abs(np.linalg.det(a @ np.swapaxes(a, 1, 2))) > 0
