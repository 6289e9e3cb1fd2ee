"""Rotated nodes: the slope pair of a driven clamp's node in the rotating frame of its drive.

A driven clamp turns its slope by a prescribed angle theta(t). Its node's slope is written
r' = R(theta(t)) w, with w the slope in the drive's frame, so that the full coordinates are
q = T(t) qt with T the identity except the 2x2 block R(theta) on each such pair. In qt the
clamp is a constant row (constraints.py), and all the time dependence of the joints is T(t):

  q = T qt,  q' = T qt' + T' qt,  q'' = T qt'' + 2 T' qt' + T'' qt.

Generalized forces and Jacobians project with T^T (an 8x8 element block turns the rows and
columns of the pair), and M = m (x) I2 gives T^T M T = M except where the pair couples with
the other nodes of its elements. T' T^T = theta' J and T'' T^T = theta'' J - theta'^2 I on a
pair (J the quarter turn), which is how the rheonomic terms are written here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .profiles import Profile

#: the quarter turn J = R(pi/2)
QUARTER_TURN = np.array([[0.0, -1.0], [1.0, 0.0]])


@dataclass(frozen=True)
class BlockHits:
    """Where the rotated pairs sit in a stack of blocks of full dofs: block, local row of the
    pair's first dof, rotated node."""

    block: np.ndarray
    local: np.ndarray
    node: np.ndarray

    def __len__(self) -> int:
        return len(self.block)


@dataclass(frozen=True)
class RotatedNodes:
    """The driven clamps' nodes: their slope dofs (k, 2) and the drives' angle profiles."""

    dofs: np.ndarray  # (k, 2) full dofs of each slope pair (r'_x, r'_y)
    profiles: tuple[Profile, ...]
    joints: tuple[int, ...]
    #: t -> (angles, rotations, rates) of the last few times asked (a step asks a handful)
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def hits(self, block_dofs: np.ndarray) -> BlockHits:
        """The rotated pairs inside blocks of full dofs (n_blocks, m)."""
        blocks, locals_, nodes = [], [], []
        for k, (dx, _) in enumerate(self.dofs):
            b, p = np.nonzero(block_dofs == dx)
            blocks.extend(b.tolist())
            locals_.extend(p.tolist())
            nodes.extend([k] * len(b))
        return BlockHits(*(np.array(x, dtype=np.intp) for x in (blocks, locals_, nodes)))

    @staticmethod
    def _matrices(angles: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """R(theta), T' T^T and T'' T^T of angles (..., k, 3) [theta, theta', theta''],
        shaped (..., k, 2, 2)."""
        theta, rate, acceleration = angles[..., 0], angles[..., 1], angles[..., 2]
        c, s = np.cos(theta), np.sin(theta)
        rotations = np.empty((*theta.shape, 2, 2))
        rotations[..., 0, 0], rotations[..., 0, 1] = c, -s
        rotations[..., 1, 0], rotations[..., 1, 1] = s, c
        first = rate[..., None, None] * QUARTER_TURN
        second = acceleration[..., None, None] * QUARTER_TURN - (rate**2)[..., None, None] * np.eye(
            2
        )
        return rotations, first, second

    def _at(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(angles, rotations, T' T^T, T'' T^T) at a time t, or at every time of an array
        (then with a leading sample axis); the last few kept."""
        array = isinstance(t, np.ndarray) and t.ndim > 0
        key = ("samples", t.astype(float).tobytes()) if array else t
        cached = self._cache.get(key)
        if cached is None:
            if array:
                angles = np.array(
                    [[p.evaluate(float(x)) for p in self.profiles] for x in t], dtype=float
                ).reshape(len(t), len(self.profiles), 3)
            else:
                angles = np.array([p.evaluate(t) for p in self.profiles], dtype=float)
            if len(self._cache) > 8:
                self._cache.clear()
            cached = self._cache[key] = (angles, *self._matrices(angles))
        return cached

    def angles(self, t: float | np.ndarray) -> np.ndarray:
        """(k, 3): theta, theta', theta'' of every drive at t ((samples, k, 3) at times t)."""
        return self._at(t)[0]

    def rotations(self, t: float | np.ndarray) -> np.ndarray:
        """R(theta(t)) of every pair, (k, 2, 2) ((samples, k, 2, 2) at times t)."""
        return self._at(t)[1]

    def rates(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """T' T^T and T'' T^T of every pair at t, (k, 2, 2) each (a leading sample axis at
        times t)."""
        _, _, first, second = self._at(t)
        return first, second

    # ------------------------------------------------------------------ vectors
    # t is a time, or an array of times with one row of vectors per time (sample rows)
    def _turn(self, vectors: np.ndarray, matrices: np.ndarray, transpose: bool) -> np.ndarray:
        out = np.array(vectors, dtype=float, copy=True)
        pairs = out[..., self.dofs]  # (..., k, 2)
        spec = "...kji,...kj->...ki" if transpose else "...kij,...kj->...ki"
        out[..., self.dofs] = np.einsum(spec, matrices, pairs)
        return out

    def to_full(self, qt: np.ndarray, t: float | np.ndarray) -> np.ndarray:
        """q = T(t) qt (any leading sample axes)."""
        return self._turn(qt, self.rotations(t), False)

    def to_frame(self, vector: np.ndarray, t: float | np.ndarray) -> np.ndarray:
        """T(t)^T v: full coordinates or a full generalized force, in the rotating frames."""
        return self._turn(vector, self.rotations(t), True)

    def frame_velocity(self, qt: np.ndarray, t: float | np.ndarray) -> np.ndarray:
        """T' qt (zero but on the pairs)."""
        first, _ = self.rates(t)
        return self._on_pairs(self.to_full(qt, t), first)

    def frame_acceleration(
        self, qt: np.ndarray, vt: np.ndarray, t: float | np.ndarray
    ) -> np.ndarray:
        """2 T' qt' + T'' qt, the acceleration of the frames (zero but on the pairs)."""
        first, second = self.rates(t)
        return 2.0 * self._on_pairs(self.to_full(vt, t), first) + self._on_pairs(
            self.to_full(qt, t), second
        )

    def _on_pairs(self, full: np.ndarray, matrices: np.ndarray) -> np.ndarray:
        """A full vector that is `matrices` times `full` on the pairs and zero elsewhere."""
        out = np.zeros_like(full)
        out[..., self.dofs] = np.einsum("...kij,...kj->...ki", matrices, full[..., self.dofs])
        return out

    # ------------------------------------------------------------------ blocks
    def project_blocks(
        self,
        blocks: np.ndarray,
        hits: BlockHits,
        t: float | np.ndarray,
        right: np.ndarray | None = None,
        right_only: bool = False,
    ) -> np.ndarray:
        """T^T B T of every block (B in full dofs): turns the pairs' rows and columns.

        right (k, 2, 2): B is first multiplied on the right by F, the pair block of a full
        matrix that is F on each pair and the identity elsewhere (zero elsewhere when
        right_only), so that T^T B F T is assembled (the rheonomic and midpoint terms).
        t an array of times: blocks (samples, n_blocks, m, m) (or one stack for every sample),
        each sample's stack turned at its time.
        """
        if len(hits) == 0 and not right_only:
            return blocks
        if not isinstance(t, np.ndarray) or t.ndim == 0:
            return self._project(blocks, hits, self.rotations(t)[hits.node], right, right_only)
        samples, (n_blocks, m) = len(t), blocks.shape[-3:-1]
        stack = np.broadcast_to(blocks, (samples, n_blocks, m, m)).reshape(-1, m, m)
        sample = np.repeat(np.arange(samples), len(hits))
        stacked = BlockHits(
            sample * n_blocks + np.tile(hits.block, samples),
            np.tile(hits.local, samples),
            np.tile(hits.node, samples),
        )
        rotations = self.rotations(t)[sample, stacked.node]
        out = self._project(stack, stacked, rotations, right, right_only)
        return out.reshape(samples, n_blocks, m, m)

    @staticmethod
    def _project(
        blocks: np.ndarray,
        hits: BlockHits,
        rotations: np.ndarray,
        right: np.ndarray | None,
        right_only: bool,
    ) -> np.ndarray:
        """project_blocks with the rotation (h, 2, 2) of every hit."""
        out = np.array(blocks, dtype=float, copy=True)
        b, p, k = hits.block, hits.local, hits.node
        pair = p[:, None] + np.arange(2)[None, :]
        if right is not None:
            columns = np.einsum(
                "hmj,hji->hmi", out[b[:, None], :, pair].transpose(0, 2, 1), right[k]
            )
            if right_only:
                out = np.zeros_like(out)
            out[b[:, None], :, pair] = columns.transpose(0, 2, 1)
        rows = out[b[:, None], pair, :]  # (h, 2, m)
        out[b[:, None], pair, :] = np.einsum("hji,hjm->him", rotations, rows)
        columns = out[b[:, None], :, pair].transpose(0, 2, 1)  # (h, m, 2)
        out[b[:, None], :, pair] = np.einsum("hmj,hji->hmi", columns, rotations).transpose(0, 2, 1)
        return out
