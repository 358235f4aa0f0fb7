"""The poles of det A: the rods' decoupled frequencies (DERIVATION.md, "Structural roots of det A").

Undamped per rod and plane (:func:`decoupled_frequencies`), and the damped
decoupled roots of axial rods in closed form (eq. 20; radial rods' damped
poles come from their solver, :meth:`RadialRodSolver.damped_pole`).
"""

from __future__ import annotations

import numpy as np

from ..system import RADIAL
from ..derived import cantilever_eigenvalues, rod_frequency_scale
from .axial import damped_axial_poles
from .model import ImpedanceModel


def decoupled_frequencies(system, count: int = 3, model: ImpedanceModel | None = None) -> list:
    """The poles of det A: each rod's frequencies when clamped to a hub spinning about a fixed axis.

    DERIVATION.md, "Structural roots of det A".

    Radial rods: rotating-cantilever frequencies in the meridian (flapwise)
    and equatorial (in-plane) planes. Axial rods: pairs |omega_n - W|,
    omega_n + W with omega_n the non-rotating bending frequencies (tip mass
    included). Undamped, rad/s, body frame.

    Returns
    -------
    list of dict
        ``{"rod": i, "plane": "meridian" | "equatorial" | "axial", "frequencies": [...]}``
    """
    W = system.spin_rate
    out = []
    model = model or ImpedanceModel(system, damping_scale=0.0)
    for kind, fr, solver, _, _ in model.rods:
        if kind == RADIAL:
            for plane in ("meridian", "equatorial"):
                out.append({"rod": fr.index, "plane": plane,
                            "frequencies": sorted((W * solver.decoupled(plane, count)).tolist())})
        else:
            out.append({"rod": fr.index, "plane": "axial", "frequencies": _axial_decoupled(fr, W, count)})
    return out


def _axial_bending_frequencies(fr, count):
    """omega_n (rad/s), n = 1..count: the axial rod's non-rotating bending frequencies, tip mass included."""
    return cantilever_eigenvalues(fr.tip_mass_ratio, count) ** 2 * rod_frequency_scale(fr.rod)


def _damped_axial_pole(fr, W, damping, near):
    """The damped decoupled root (rad/s, Im >= 0) of an axial rod nearest ``near`` (closed form)."""
    cands = np.array([complex(c.real, abs(c.imag)) for w in _axial_bending_frequencies(fr, 3)
                      for c in damped_axial_poles(w, W, damping)])
    return cands[np.argmin(np.abs(cands - near))]


def _axial_decoupled(fr, W, count):
    """|omega_n - W|, omega_n + W (rad/s, ascending) of an axial rod, n = 1..count."""
    wn = _axial_bending_frequencies(fr, count)
    return sorted(np.concatenate([np.abs(wn - W), wn + W]).tolist())


def covering_frequencies(frequencies, reach: float, count: int = 4, limit: int = 256) -> np.ndarray:
    """The lowest decoupled frequencies of one rod and plane, up to a mode or two above ``reach``.

    ``frequencies(count)``: the lowest ``count`` frequencies, ascending (1-d float, any unit;
    ``reach`` in the same unit). The next count is extrapolated from the top two modes as
    omega_k ~ k^p, the local exponent p clipped to [1, 2] (a rod's modes grow like k, a
    string or cable-like rod, to k^2, a beam), by at most 1.5 ``count`` + 1 per step, so
    that an exponent still rising (a cable-like rod turning beam-like) is measured again
    before the last step. A doubled count overshoots far instead: its top mode lay 3-5x
    above ``reach`` on a long wire boom, where the refinement of that mode could not be
    resolved. At most ``limit`` modes (then the list may end below ``reach``).
    """
    while True:
        w = np.asarray(frequencies(count), dtype=float)
        if w[-1] > reach or count >= limit:
            return w
        p = 1.0
        if w.size >= 2 and w[-1] > w[-2] > 0:
            p = float(np.clip(np.log(w[-1] / w[-2]) / np.log(count / (count - 1)), 1.0, 2.0))
        target = int(np.ceil(count * (reach / max(w[-1], 1e-300)) ** (1.0 / p)))
        count = min(limit, max(count + 1, min(target, count + count // 2 + 1)))
