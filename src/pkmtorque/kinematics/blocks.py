"""Minimum-norm solutions of the kinematic systems, block by block.

The system matrix ``A = [J_c; J_task]`` of a parallel mechanism is sparse in a fixed pattern:
a leg's loop rows involve only that leg's joints and the platform's, the task rows only the
platform's. Permuted to block-triangular form (Dulmage-Mendelsohn), the square part splits into
small diagonal blocks (the platform, then one block per leg) solved one after the other, and
the underdetermined part (idle motions: a rod's spin) into independent blocks solved for their
minimum norm. For the 8-UPS platform a (30 x 30) solve becomes one (6 x 6) and eight (3 x 3)
ones; batched over N configurations that is several times faster, with the same result as a
dense ``pinv(A) b`` (the minimum-norm solution: the square part is unique, and the
underdetermined blocks share no column with any other row).

The decomposition is structural (the sparsity pattern, from the kinematic tree), computed once
per mechanism with ``scipy.sparse.csgraph`` (maximum bipartite matching and strongly
connected components).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, maximum_bipartite_matching

__all__ = ["BlockSolver", "Block", "small_det", "small_solve", "structural_pattern"]


def structural_pattern(model: pin.Model, row_frames: list[tuple[int, ...]], sizes: list[int]):
    """Where the system matrix can be non-zero: a row group (a loop, a task block) involves
    the velocities of the joints that support its frames.

    Args:
        model: the Pinocchio model.
        row_frames: per row group, the frame ids it involves (a loop's two frames, a task
            block's frame).
        sizes: per row group, its number of rows.

    Returns:
        (sum(sizes), nv) booleans.
    """
    out = np.zeros((sum(sizes), model.nv), dtype=bool)
    row = 0
    for fids, size in zip(row_frames, sizes):
        for fid in fids:
            for jid in model.supports[model.frames[fid].parentJoint]:
                if jid > 0:
                    jm = model.joints[jid]
                    out[row : row + size, jm.idx_v : jm.idx_v + jm.nv] = True
        row += size
    return out


@dataclass(frozen=True)
class Block:
    """One block of the decomposition.

    Attributes:
        rows: its rows of A.
        cols: its columns (the unknowns it determines).
        known: columns of earlier blocks that its rows involve (already solved).
        square: whether rows and columns are as many (else: more columns, minimum norm).
    """

    rows: np.ndarray
    cols: np.ndarray
    known: np.ndarray
    square: bool


class BlockSolver:
    """Block-triangular minimum-norm solver for one sparsity pattern.

    Args:
        pattern: (r, c) booleans, True where A may be non-zero (r <= c).

    Attributes:
        blocks: the blocks in solving order; empty when the pattern is structurally rank
            deficient (:attr:`usable` False: use a dense solver).
    """

    def __init__(self, pattern: np.ndarray):
        pattern = np.asarray(pattern, dtype=bool)
        self.shape = pattern.shape
        self.blocks: list[Block] = []
        self._plan: list | None = None
        self._plan_t: list | None = None
        self._plan_f: list | None = None
        self._det_groups: list | None = None
        r, c = pattern.shape
        if r == 0 or r > c:
            return
        match = maximum_bipartite_matching(sp.csr_matrix(pattern), perm_type="column")
        if np.any(match < 0):
            return  # a row with no column of its own: structurally singular
        row_of = np.full(c, -1)
        row_of[match] = np.arange(r)
        # underdetermined part: columns reached from unmatched columns by alternating paths
        h_cols, h_rows = set(np.flatnonzero(row_of < 0)), set()
        todo = list(h_cols)
        while todo:
            col = todo.pop()
            for row in np.flatnonzero(pattern[:, col]):
                if row not in h_rows:
                    h_rows.add(int(row))
                    nxt = int(match[row])
                    if nxt not in h_cols:
                        h_cols.add(nxt)
                        todo.append(nxt)
        s_cols = np.array([k for k in range(c) if k not in h_cols], dtype=int)
        self.blocks = self._square_blocks(pattern, match, row_of, s_cols)
        self.blocks += self._free_blocks(pattern, sorted(h_rows), sorted(h_cols), s_cols)

    @property
    def usable(self) -> bool:
        return bool(self.blocks)

    @staticmethod
    def _square_blocks(pattern, match, row_of, s_cols) -> list[Block]:
        """Strongly connected components of 'the row matched to column u involves column v',
        in an order where every block comes after the blocks it involves."""
        if s_cols.size == 0:
            return []
        pos = {int(k): i for i, k in enumerate(s_cols)}
        edges = [
            (pos[int(u)], pos[int(v)])
            for u in s_cols
            for v in np.flatnonzero(pattern[row_of[u]])
            if int(v) in pos and v != u
        ]
        n = s_cols.size
        ij = np.array(edges, dtype=int).reshape(-1, 2)
        graph = sp.csr_matrix((np.ones(len(ij)), (ij[:, 0], ij[:, 1])), shape=(n, n))
        k, labels = connected_components(graph, directed=True, connection="strong")
        deps = {a: set() for a in range(k)}
        for u, v in ij:
            if labels[u] != labels[v]:
                deps[labels[u]].add(labels[v])
        order, seen = [], set()

        def visit(a):  # dependencies first (depth-first post-order)
            seen.add(a)
            for b in sorted(deps[a]):
                if b not in seen:
                    visit(b)
            order.append(a)

        for a in range(k):
            if a not in seen:
                visit(a)
        blocks, solved = [], set()
        for a in order:
            cols = s_cols[labels == a]
            rows = np.sort(row_of[cols])
            involved = set(np.flatnonzero(pattern[rows].any(axis=0)).tolist())
            known = np.array(sorted((involved - set(cols.tolist())) & solved), dtype=int)
            blocks.append(Block(rows, np.sort(cols), known, True))
            solved |= set(cols.tolist())
        return blocks

    @staticmethod
    def _free_blocks(pattern, h_rows, h_cols, s_cols) -> list[Block]:
        """Connected components of the underdetermined part (each solved for minimum norm)."""
        if not h_cols:
            return []
        rows, cols = np.array(h_rows, dtype=int), np.array(h_cols, dtype=int)
        if rows.size == 0:  # columns no row involves: they stay zero (least norm)
            return [Block(rows, cols, np.zeros(0, int), False)]
        sub = pattern[np.ix_(rows, cols)]
        nr = rows.size
        graph = sp.bmat([[None, sp.csr_matrix(sub)], [sp.csr_matrix(sub.T), None]])
        k, labels = connected_components(graph, directed=False)
        blocks = []
        for a in range(k):
            br = rows[labels[:nr] == a]
            bc = cols[labels[nr:] == a]
            known = np.array([v for v in s_cols if br.size and pattern[br, v].any()], dtype=int)
            blocks.append(Block(br, bc, known, False))
        return blocks

    def _stages(self) -> list[list[Block]]:
        """The blocks grouped into stages of mutually independent blocks of one shape (solved
        together in one batched call), each stage after every block it involves."""
        level: dict[int, int] = {}
        owner = {}
        for k, blk in enumerate(self.blocks):
            deps = {owner[c] for c in blk.known.tolist()}
            level[k] = 1 + max((level[d] for d in deps), default=-1)
            for c in blk.cols.tolist():
                owner[c] = k
        groups: dict[tuple, list[Block]] = {}
        for k, blk in enumerate(self.blocks):
            key = (level[k], blk.square, blk.rows.size, blk.cols.size, blk.known.size)
            groups.setdefault(key, []).append(blk)
        return [groups[key] for key in sorted(groups)]

    @property
    def square(self) -> bool:
        """Whether every block is square (no idle motions)."""
        return self.usable and all(blk.square for blk in self.blocks)

    def det_signs(self, a: np.ndarray) -> np.ndarray:
        """Per sample, the signs of the determinants of the diagonal blocks, (N, blocks): a
        working mode finer than the sign of det(a) (their product, up to the constant sign of
        the permutation to block form), which two flips in two legs leave unchanged. For a
        square structure only; 0 where a block is singular."""
        if self._det_groups is None:  # blocks of one size: one gather, one closed form
            sizes: dict[int, list[int]] = {}
            for k, blk in enumerate(self.blocks):
                sizes.setdefault(blk.rows.size, []).append(k)
            self._det_groups = [
                (
                    np.array(ks),
                    np.stack([self.blocks[k].rows for k in ks]),
                    np.stack([self.blocks[k].cols for k in ks]),
                )
                for ks in sizes.values()
            ]
        n = a.shape[0]
        out = np.empty((n, len(self.blocks)))
        for ks, rows, cols in self._det_groups:
            out[:, ks] = np.sign(small_det(_gather(a, rows, cols))).reshape(n, ks.size)
        return out

    def solve_transposed(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``x`` with ``a^T x = b`` for a square structure: (N, r, r) matrices, (N, r) or
        (N, r, k) right-hand sides; the blocks in reverse order (``a^T`` is block upper
        triangular where ``a`` is block lower triangular).

        Raises:
            numpy.linalg.LinAlgError: a diagonal block is singular at some sample.
            ValueError: the structure is not square.
        """
        if not self.square:
            raise ValueError("solve_transposed needs a square block structure")
        plan = self._transposed_plan()
        vector = b.ndim == 2
        if vector:
            b = b[..., None]
        n, r, _ = a.shape
        k = b.shape[2]
        x = np.zeros((n, r, k))
        for rows, cols, flat_rows, flat_cols, solved in plan:
            nb, size = rows.shape
            rhs = b[:, flat_cols]
            if solved is not None:  # the rows of the stages solved so far (x is zero elsewhere)
                rhs = rhs - np.swapaxes(_sub(a, solved, flat_cols), 1, 2) @ x[:, solved]
            if nb == 1:
                m = np.swapaxes(_sub(a, flat_rows, flat_cols), 1, 2)
            else:
                m = np.swapaxes(_gather(a, rows, cols), 1, 2)
            sol = small_solve(m, rhs.reshape(n * nb, size, k))
            x[:, flat_rows] = sol.reshape(n, -1, k)
        return x[..., 0] if vector else x

    def _transposed_plan(self) -> list:
        """The stages in reverse order, each with its rows and columns (slices where
        contiguous) and the rows of the stages before it in that order (``None`` for none)."""
        if self._plan_t is None:
            self._prepare()
            self._plan_t, solved = [], []
            for rows, cols, _, _ in reversed(self._plan):
                flat_rows, flat_cols = rows.reshape(-1), cols.reshape(-1)
                prior = _index(np.sort(np.array(solved, dtype=int))) if solved else None
                self._plan_t.append((rows, cols, _index(flat_rows), _index(flat_cols), prior))
                solved += flat_rows.tolist()
        return self._plan_t

    def _prepare(self) -> None:
        if self._plan is None:
            self._plan = []
            for stage in self._stages():
                rows = np.stack([blk.rows for blk in stage])
                cols = np.stack([blk.cols for blk in stage])
                known = bool(stage[0].known.size)
                self._plan.append((rows, cols, known, stage[0].square))

    def solve(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The minimum-norm x with ``a x = b`` for (N, r, c) matrices and (N, r, k) or (N, r)
        right-hand sides, block by block.

        Raises:
            numpy.linalg.LinAlgError: a diagonal block is singular at some sample (the caller
                decides what that means).
        """
        vector = b.ndim == 2
        if vector:
            b = b[..., None]
        n, _, c = a.shape
        k = b.shape[2]
        x = np.zeros((n, c, k))
        for rows, cols, flat_rows, flat_cols, known, square in self._forward_plan():
            nb, r = rows.shape
            if r == 0:
                continue
            rhs = b[:, flat_rows]
            if known is not None:  # the columns solved so far (x is zero elsewhere)
                rhs = rhs - _sub(a, flat_rows, known) @ x[:, known]
            m = _sub(a, flat_rows, flat_cols) if nb == 1 else _gather(a, rows, cols)
            rhs = rhs.reshape(n * nb, r, k)
            if square:
                sol = small_solve(m, rhs)
            else:  # minimum norm: m^T (m m^T)^-1 rhs
                mt = np.swapaxes(m, -1, -2)
                sol = mt @ small_solve(m @ mt, rhs)
            x[:, flat_cols] = sol.reshape(n, -1, k)
        return x[..., 0] if vector else x

    def _forward_plan(self) -> list:
        """The stages in order, each with its rows and columns (slices where contiguous), the
        columns its rows involve among those solved before it (``None`` for none), and
        whether it is square."""
        if self._plan_f is None:
            self._prepare()
            self._plan_f = []
            solved: set[int] = set()
            for stage in self._stages():
                rows = np.stack([blk.rows for blk in stage])
                cols = np.stack([blk.cols for blk in stage])
                known = sorted({int(c) for blk in stage for c in blk.known} & solved)
                self._plan_f.append(
                    (
                        rows,
                        cols,
                        _index(rows.reshape(-1)),
                        _index(cols.reshape(-1)),
                        _index(np.array(known, dtype=int)) if known else None,
                        stage[0].square,
                    )
                )
                solved |= set(cols.reshape(-1).tolist())
        return self._plan_f


def _index(idx: np.ndarray) -> np.ndarray | slice:
    """Indices as a slice where they are contiguous and increasing (a view, not a copy)."""
    if idx.size and np.array_equal(idx, np.arange(idx[0], idx[0] + idx.size)):
        return slice(int(idx[0]), int(idx[0]) + idx.size)
    return idx


def _sub(a: np.ndarray, rows: np.ndarray | slice, cols: np.ndarray | slice) -> np.ndarray:
    """``a[:, rows][:, :, cols]`` for stacked (N, r, c) ``a`` (a view where both are slices)."""
    if isinstance(rows, slice) or isinstance(cols, slice):
        return a[:, rows, cols]
    return a[:, rows[:, None], cols[None, :]]


def _gather(a: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """The (N * blocks, r, c) diagonal blocks of a stage (rows (B, r), cols (B, c))."""
    n = a.shape[0]
    return a[:, rows[:, :, None], cols[:, None, :]].reshape(
        n * rows.shape[0], *rows.shape[1:], cols.shape[1]
    )


def small_det(m: np.ndarray) -> np.ndarray:
    """Determinants of stacked (K, r, r) matrices: closed forms for r <= 3."""
    r = m.shape[-1]
    if r == 1:
        return m[:, 0, 0].copy()
    if r == 2:
        return m[:, 0, 0] * m[:, 1, 1] - m[:, 0, 1] * m[:, 1, 0]
    if r == 3:
        return (
            m[:, 0, 0] * (m[:, 1, 1] * m[:, 2, 2] - m[:, 1, 2] * m[:, 2, 1])
            - m[:, 0, 1] * (m[:, 1, 0] * m[:, 2, 2] - m[:, 1, 2] * m[:, 2, 0])
            + m[:, 0, 2] * (m[:, 1, 0] * m[:, 2, 1] - m[:, 1, 1] * m[:, 2, 0])
        )
    return np.linalg.det(m)


def small_solve(m: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``solve(m, b)`` for stacked (K, r, r) matrices: closed forms (adjugate) for r <= 3,
    where LAPACK's per-matrix overhead would dominate, else ``numpy.linalg.solve``.

    Raises:
        numpy.linalg.LinAlgError: some matrix is exactly singular (as numpy's solve does).
    """
    r = m.shape[-1]
    if r > 3:
        return np.linalg.solve(m, b)
    if r == 1:
        det = m[:, 0, 0]
        adj = np.ones_like(m)
    elif r == 2:
        det = m[:, 0, 0] * m[:, 1, 1] - m[:, 0, 1] * m[:, 1, 0]
        adj = np.empty_like(m)
        adj[:, 0, 0], adj[:, 1, 1] = m[:, 1, 1], m[:, 0, 0]
        adj[:, 0, 1], adj[:, 1, 0] = -m[:, 0, 1], -m[:, 1, 0]
    else:
        adj = np.empty_like(m)
        adj[:, 0, 0] = m[:, 1, 1] * m[:, 2, 2] - m[:, 1, 2] * m[:, 2, 1]
        adj[:, 0, 1] = m[:, 0, 2] * m[:, 2, 1] - m[:, 0, 1] * m[:, 2, 2]
        adj[:, 0, 2] = m[:, 0, 1] * m[:, 1, 2] - m[:, 0, 2] * m[:, 1, 1]
        adj[:, 1, 0] = m[:, 1, 2] * m[:, 2, 0] - m[:, 1, 0] * m[:, 2, 2]
        adj[:, 1, 1] = m[:, 0, 0] * m[:, 2, 2] - m[:, 0, 2] * m[:, 2, 0]
        adj[:, 1, 2] = m[:, 0, 2] * m[:, 1, 0] - m[:, 0, 0] * m[:, 1, 2]
        adj[:, 2, 0] = m[:, 1, 0] * m[:, 2, 1] - m[:, 1, 1] * m[:, 2, 0]
        adj[:, 2, 1] = m[:, 0, 1] * m[:, 2, 0] - m[:, 0, 0] * m[:, 2, 1]
        adj[:, 2, 2] = m[:, 0, 0] * m[:, 1, 1] - m[:, 0, 1] * m[:, 1, 0]
        det = m[:, 0, 0] * adj[:, 0, 0] + m[:, 0, 1] * adj[:, 1, 0] + m[:, 0, 2] * adj[:, 2, 0]
    if not np.all(det != 0):
        raise np.linalg.LinAlgError("Singular matrix")
    return (adj @ b) / det[:, None, None]
