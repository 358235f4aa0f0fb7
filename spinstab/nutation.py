"""Which root is the nutation: the one identification rule of every model.

The definition and its justification are in ``impedance/DERIVATION.md``,
section "The nutation mode on both sides of the limit". In short: the nutation
is the hub's transverse-rotation mode governed by the margin matrix K. Below
the limit (K positive definite, no supercritical rod) every mode carries
positive energy and decays with internal damping; the nutation is the root
continued from the rigid composite's nutation. Beyond the limit (K with
negative eigenvalues) the nutation is the mode of negative energy: it grows
with internal damping (undamped: it would grow under a small damping on every
rod), and it is that growing mode of the hub, never a decaying rod mode. The
rule needs, per root, its transverse hub share and whether it grows (or would
grow under damping); each model supplies those, this module decides.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: hub transverse-rotation share below which a root is not a nutation candidate
MIN_SHARE = 0.05
#: candidates closer than this (relative) to the chosen root, with at least half its share:
#: a veering, reported as ambiguous
VEERING = 0.1


@dataclass
class Identification:
    """The identified nutation: index into the root list, ambiguity, candidates.

    Attributes
    ----------
    index : int
        Index of the nutation root in the list given to :func:`identify`.
    ambiguous : bool
        True where another candidate root of the same kind (growing or not)
        lies within 10% of the chosen one with at least half its hub share
        (a veering with a rod mode): either could carry the name; also where
        the root continued from the rigid body had less than half the hub
        share of the best candidate and was overruled (it slipped to a rod
        branch at a veering); and beyond the limit where several candidates
        grow with at least half its hub share (a supercritical rod adds a
        growing mode of its own: the energy argument no longer singles one out).
    candidates : list of int
        Indices of the chosen root and of the roots it is ambiguous with.
    growing_other : list of int
        Indices of growing roots that are not the nutation (rod modes: a
        supercritical axial rod).
    """

    index: int
    ambiguous: bool = False
    candidates: list = field(default_factory=list)
    growing_other: list = field(default_factory=list)


def quasi_static_nutation(K, inertia, spin_rate: float) -> complex:
    """The nutation the margin matrix predicts: the rigid-body formula with the elastic K.

    Parameters
    ----------
    K : array_like, shape (2, 2)
        Margin matrix, kg m^2 (rods condensed statically, rotors included).
    inertia : array_like, shape (3, 3)
        Composite inertia matrix, kg m^2 (only the transverse 2x2 block is used).
    spin_rate : float
        W, rad/s.

    Returns
    -------
    complex
        s = j W sqrt(det K / det J12), rad/s (body frame); imaginary for a
        definite K, real for an indefinite one. Exact for a rigid craft; for an
        elastic one the low-frequency (quasi-static) limit, accurate where the
        nutation is slow compared with the rod modes, i.e. near the limit.
    """
    K = np.asarray(K, dtype=float)
    J = np.asarray(inertia, dtype=float)[:2, :2]
    return 1j * spin_rate * np.sqrt(complex(np.linalg.det(K) / np.linalg.det(J)))


def identify(s, share, growing, unstable: bool, continued: int | None = None,
             estimate: complex | None = None) -> Identification:
    """The nutation among roots s (one identification rule for every model).

    Parameters
    ----------
    s : array_like of complex, shape (n,)
        Roots, rad/s (either half-plane of Im s; compared as Im s >= 0).
    share : array_like of float, shape (n,)
        Transverse hub-rotation share of each root's mode (0..1).
    growing : array_like of bool, shape (n,)
        Whether the root grows (damped) or would grow under a small internal
        damping on every rod (undamped: negative energy).
    unstable : bool
        K not positive definite (Kulla's verdict without the rod test).
    continued : int, optional
        Index of the root that carries the name by continuation: below the limit the
        root reached from s = 0 at the critical hub inertia (:mod:`spinstab.branch`),
        else the one continued from the rigid composite's nutation.
    estimate : complex, optional
        :func:`quasi_static_nutation`, used to choose among several
        candidates of the right kind.

    Returns
    -------
    Identification
    """
    s = np.asarray(s, dtype=complex)
    s = np.where(s.imag < 0, s.conj(), s)
    share = np.asarray(share, dtype=float)
    growing = np.asarray(growing, dtype=bool)
    n = s.size
    if n == 0:
        raise ValueError("no roots to identify the nutation among")
    cands = [i for i in range(n) if share[i] >= MIN_SHARE] or list(range(n))
    pool = [i for i in cands if growing[i] == bool(unstable)]
    if not pool:
        # nothing of the expected kind (e.g. a band too narrow): the continued root, else all
        pool = [continued] if continued is not None else cands
    best = max(share[k] for k in pool)
    override = None
    if continued is not None and continued in pool and not unstable and share[continued] < 0.5 * best:
        # the homotopy ended on a mode the hub barely takes part in while a mode of at least
        # twice its hub share is there: it slipped to a rod branch at a veering; the strong
        # hub modes decide (nearest the estimate), and the result is marked ambiguous
        override = continued
        pool = [k for k in pool if share[k] >= 0.5 * best]
    if continued is not None and continued in pool and not unstable:
        i = continued
    elif estimate is not None:
        e = complex(abs(estimate.real), abs(estimate.imag))
        i = min(pool, key=lambda k: (abs(s[k] - e), -share[k]))
    elif continued is not None and continued in pool:
        i = continued
    else:
        i = max(pool, key=lambda k: share[k])
    scale = max(abs(s[i]), 1e-300)
    close = [k for k in pool if k != i and abs(s[k] - s[i]) <= VEERING * scale
             and share[k] >= 0.5 * share[i]]
    if override is not None and override not in close:
        close.append(override)
    if unstable and growing[i]:
        # beyond the limit with every rod subcritical exactly one mode grows (the energy
        # argument); several growing hub modes (a supercritical rod adds one of its own, with as
        # large a hub share) leave the choice open: the others are candidates too
        close += [k for k in pool if k != i and k not in close and growing[k] and share[k] >= 0.5 * share[i]]
    others = [k for k in range(n) if growing[k] and k != i]
    return Identification(index=int(i), ambiguous=bool(close), candidates=[int(i)] + [int(k) for k in close],
                          growing_other=[int(k) for k in others])
