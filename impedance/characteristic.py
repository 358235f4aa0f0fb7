"""The characteristic function D(s) = det A_act(s) / (s^2 (s^2 + W^2)^f) and hub null vectors.

DERIVATION.md, "Structural roots of det A" (the factors divided out) and
"Root finding (solve.py, tracking.py)" (decoupled blocks); the null vectors
name the nutation's direction ("The nutation mode on both sides of the limit").
"""

from __future__ import annotations

import numpy as np

from .model import ImpedanceModel


class CharacteristicFunction:
    """D(s) = det A_act(s) / (s^2 (s^2 + W^2)^f), vectorised over s.

    DERIVATION.md, "Structural roots of det A".

    With ``block`` (indices into the six dofs, a block of A that decouples
    from the rest, see :func:`decoupled_blocks`) the determinant of that block
    only, with the structural factors that belong to it: 1/s for each of
    Omega3~ and c3 it contains, 1/(s^2 + W^2) if it contains c1 (free
    translation).
    """

    def __init__(self, model: ImpedanceModel, elastic_scale: float = 1.0, block=None):
        self.model = model
        self.elastic_scale = elastic_scale
        self.W = model.W
        self.free = model.system.translation == "free"
        dofs = list(model.dofs)
        self.block = tuple(dofs if block is None else block)
        self._pos = [dofs.index(d) for d in self.block]
        self.n = len(self.block)
        self.divided = [i for i, d in enumerate(self.block) if d in (2, 5)]
        self.drift = self.free and 3 in self.block
        # characteristic scale so that D is O(1)-ish: products of inertia-like entries
        J = model.system.mass_properties.inertia
        M = model.system.mass_properties.mass
        self._scale = float(np.prod([np.trace(J) / 3 * self.W if d < 3 else M * self.W for d in self.block]))

    def __call__(self, s):
        s = np.asarray(s, dtype=complex)
        return self.from_matrix(s, self.model.active(s, self.elastic_scale))

    def from_matrix(self, s, A):
        """D at s from the active matrix A(s) (shape np.shape(s) + (n, n)) evaluated by the caller."""
        idx = np.array(self._pos)
        A = A[..., idx[:, None], idx[None, :]]
        # divide the Omega3~ and c3 columns by s (exact structural zeros at s = 0)
        for c in self.divided:
            A[..., :, c] /= np.where(s == 0, 1e-300, s)[..., None]
        d = np.linalg.det(A) / self._scale * self.W ** len(self.divided)
        if self.drift:
            d = d / ((s * s + self.W ** 2) / self.W ** 2)
        return d


class _BlockDeterminants:
    """D of every decoupled block of one model from a single evaluation of A per call.

    ``f(s, which)``: s (1-d) and, per point, the index of its block in
    ``blocks``; the root finders iterate on roots of all blocks together.
    """

    def __init__(self, model, blocks, elastic_scale: float = 1.0):
        self.model, self.scale = model, elastic_scale
        self.D = [CharacteristicFunction(model, elastic_scale, b) for b in blocks]

    def __call__(self, s, which):
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        which = np.broadcast_to(np.asarray(which), s.shape)
        A = self.model.active(s, self.scale)
        out = np.empty(s.shape, dtype=complex)
        with np.errstate(divide="ignore", invalid="ignore"):
            for b in np.unique(which):
                sel = which == b
                out[sel] = self.D[b].from_matrix(s[sel], A[sel])
        return out


#: two generic points (in units of W) at which the sparsity pattern of A is read
PATTERN_POINTS = (0.37 + 0.91j, 0.11 + 2.3j)


def decoupled_blocks(model: ImpedanceModel, active=None) -> list:
    """Blocks of the active dofs that A(s) never couples (Kulla's decoupling statements).

    DERIVATION.md, "Root finding (solve.py, tracking.py)": blocks.

    Connected components of the pattern of A at a generic complex s (entries
    below 1e-12 of the largest count as zero): e.g. (Omega3~, c3) for two
    opposite equal radial rods. Their determinants are scanned separately, so
    that roots of decoupled subsystems that cross do not hide each other.
    ``active``: A on the active dofs at ``W * PATTERN_POINTS`` (shape (2, n, n)),
    where the caller has evaluated it already.
    """
    W = model.W
    if active is None:
        active = model.active(W * np.array(PATTERN_POINTS))
    A = np.abs(active).max(axis=0)
    dofs = list(model.dofs)
    link = (A + A.T) > 1e-12 * A.max()
    parent = list(range(len(dofs)))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i in range(len(dofs)):
        for j in range(len(dofs)):
            if link[i, j]:
                parent[root(i)] = root(j)
    groups = {}
    for i, d in enumerate(dofs):
        groups.setdefault(root(i), []).append(d)
    return sorted((tuple(g) for g in groups.values()), key=lambda g: g[0])


def _phase(n_dof: int, n_divided: int) -> complex:
    # det of n x n at s = j omega is j^(n - n_divided) times real (after the 1/s columns)
    return (-1j) ** (n_dof - n_divided)


def _transverse_share(v, model) -> float:
    """Share of (Omega1, Omega2) in the kinetic metric diag(I1, I2, I3, M, M, M) of a hub vector."""
    mp = model.system.mass_properties
    G = np.array([mp.inertia[0, 0], mp.inertia[1, 1], mp.inertia[2, 2]] + [mp.mass] * 3)[list(model.dofs)]
    metric = G * np.abs(v) ** 2
    return float((metric[0] + metric[1]) / metric.sum())


def hub_null_vector(s, model):
    """Null vector of A(s) on the active dofs, and its transverse-rotation share.

    Where two roots of decoupled subsystems (e.g. the nutation and an Omega3~
    mode of a symmetric craft) nearly coincide, the near-null space has two
    dimensions and a plain SVD mixes them: the near-null singular vector with
    the largest (Omega1, Omega2) share is taken.
    """
    _, sv, vh = np.linalg.svd(model.active(s))
    cands = [vh[-1].conj()]
    if len(sv) > 1 and sv[-2] <= 1e-7 * sv[0]:
        cands.append(vh[-2].conj())
    shares = [_transverse_share(v, model) for v in cands]
    i = int(np.argmax(shares))
    return cands[i], shares[i]


def nutation_direction(s, model) -> str:
    """Prograde/retrograde from the hub's null vector at the root s (sign of Im(Omega1 conj Omega2)).

    "divergent" for a real root.
    """
    if abs(s.imag) <= 1e-9 * abs(s):
        return "divergent"
    v, _ = hub_null_vector(s, model)
    return "prograde" if (v[0] * np.conj(v[1])).imag > 0 else "retrograde"


class _Scaled:
    """An ImpedanceModel view with the rods' elastic parts scaled (for null vectors)."""

    def __init__(self, model, scale):
        self.model, self.scale = model, scale
        self.system, self.dofs = model.system, model.dofs

    def active(self, s):
        return self.model.active(s, self.scale)

