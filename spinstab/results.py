"""Result types shared by the models (one definition, the same JSON contract)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: A root with |Re s| below this fraction of |s| is drawn neutral in every figure: the round-off
#: in Re s of an undamped root is ~1e-16-1e-13 |s|, a damped rod's growth rate -zeta |s| with
#: zeta >= ~1e-6 in practice.
NEUTRAL_FLOOR = 1e-9


def growth_classes(re, im, floor: float = NEUTRAL_FLOOR):
    """-1 decaying, 0 neutral (|Re s| < floor |s|), +1 growing, per root.

    ``re``, ``im``: Re s (1/s) and Im s (rad/s), arrays of one shape; returns int, that shape.
    """
    re, im = np.asarray(re, dtype=float), np.asarray(im, dtype=float)
    mag = np.hypot(re, im)
    cls = np.sign(re)
    cls[np.abs(re) < floor * np.maximum(mag, 1e-300)] = 0
    return cls.astype(int)


def growth_norm(growth):
    """The colour scale of growth rates in every Campbell figure (matplotlib SymLogNorm).

    ``growth``: Re s (1/s) of the roots that are not neutral (:func:`growth_classes`),
    1-d, not empty. Symmetric about 0 up to the largest |Re s|, logarithmic down to the
    smallest (at most 4 decades), so that a weakly damped mode is not drawn in the grey
    of the neutral ones.
    """
    from matplotlib.colors import SymLogNorm

    g = np.abs(np.asarray(growth, dtype=float))
    gmax, gmin = float(g.max()), float(g.min())
    return SymLogNorm(linthresh=max(gmin, gmax * 1e-4), linscale=0.3, vmin=-gmax, vmax=gmax)


def growth_ticks(norm) -> list:
    """Colour-bar ticks (1/s) of a :func:`growth_norm`: 0, +-the largest |Re s| and, where the
    scale spans more than three decades, +-1/100 of it (apart from 0 on the bar)."""
    gmax = float(norm.vmax)
    mid = [gmax / 100] if gmax / 100 >= 10 * norm.linthresh else []
    return sorted([-gmax] + [-m for m in mid] + [0.0] + mid + [gmax])


def label_growth_colorbar(colorbar) -> None:
    """Put :func:`growth_ticks` on a colour bar of a :func:`growth_norm` scale, labelled in 1/s."""
    ticks = growth_ticks(colorbar.norm)
    colorbar.set_ticks(ticks)
    colorbar.set_ticklabels([f"{t:.1e}" if t else "0" for t in ticks])


@dataclass
class Root:
    """One natural frequency of a model.

    Attributes
    ----------
    s : complex
        Root of the characteristic equation, rad/s (body frame); Im s >= 0.
    kind : str
        "nutation", "rod", "uncoupled" (a rod mode the hub does not feel) or "other".
    """

    s: complex
    kind: str = "rod"

    @property
    def frequency(self) -> float:
        """Body-frame frequency Im s, rad/s."""
        return float(self.s.imag)

    @property
    def growth_rate(self) -> float:
        """Re s, 1/s (positive: growing)."""
        return float(self.s.real)

    @property
    def damping_ratio(self) -> float:
        """-Re s / |s| (dimensionless)."""
        return float(-self.s.real / abs(self.s)) if self.s != 0 else 0.0

    def to_dict(self) -> dict:
        return {"s": [float(self.s.real), float(self.s.imag)], "frequency": self.frequency,
                "damping_ratio": self.damping_ratio, "kind": self.kind}


# ----------------------------------------------------------------------------------------------
# The typed answers every method gives (the harness compares these, whatever the model)
@dataclass
class Stability:
    """Stability with internal damping, in the same terms for every model.

    Attributes
    ----------
    stable : bool or None
        The verdict (None: the model cannot decide, e.g. an undecided record).
    margin : float or None
        Smallest eigenvalue of the margin matrix K, kg m^2.
    margin_matrix : ndarray, shape (2, 2), or None
        K, kg m^2.
    supercritical_rods : list of int
        Rods spinning above their own static stability limit.
    """

    stable: bool | None
    margin: float | None = None
    margin_matrix: object = None
    supercritical_rods: list = field(default_factory=list)

    @classmethod
    def of(cls, native) -> "Stability":
        """Convert a model's native stability result (impedance or modal ``StabilityResult``)."""
        import numpy as np

        return cls(stable=None if native.stable is None else bool(native.stable), margin=float(native.margin),
                   margin_matrix=np.asarray(native.margin_matrix),
                   supercritical_rods=list(getattr(native, "supercritical_rods", [])))

    def components(self, keep_diagonal: bool = True) -> dict:
        """The margin's components: ``min eig``, ``K11``, ``K22`` (kg m^2)."""
        import numpy as np

        out = {"min eig": None if self.margin is None else float(self.margin)}
        if self.margin_matrix is not None:
            K = np.asarray(self.margin_matrix)
            out["K11"], out["K22"] = float(K[0, 0]), float(K[1, 1])
        return out


@dataclass
class Nutation:
    """The nutation of a model, one sign convention for all.

    Attributes
    ----------
    signed_frequency : float
        Body-frame nutation frequency, rad/s: > 0 prograde (the hub's
        transverse angular velocity (Omega1, Omega2) turns in the sense of
        the spin, +3), < 0 retrograde, 0 divergent (real root).
    growth_rate : float or None
        Re s, 1/s (> 0 growing); None when the model cannot resolve its sign.
    s : complex or None
        The root, rad/s (Im s >= 0), where the model has one.
    frequency_uncertainty, growth_rate_uncertainty : float or None
        Standard uncertainties (rad/s, 1/s) where the model states them
        (a fitted record).
    note : str
        Diagnostics (e.g. a fit's message).
    ambiguous : bool
        The model's identification of the nutation among its roots is not
        unique (another root has a comparable claim).
    candidates : list of complex
        The competing roots when ambiguous, rad/s.
    """

    signed_frequency: float
    growth_rate: float | None
    s: complex | None = None
    frequency_uncertainty: float | None = None
    growth_rate_uncertainty: float | None = None
    note: str = ""
    ambiguous: bool = False
    candidates: list = field(default_factory=list)

    @property
    def frequency(self) -> float:
        """|signed_frequency|, rad/s."""
        return abs(float(self.signed_frequency))

    @property
    def direction(self) -> str:
        """"prograde", "retrograde" or "divergent"."""
        f = float(self.signed_frequency)
        return "prograde" if f > 0 else ("retrograde" if f < 0 else "divergent")

    @classmethod
    def of(cls, native) -> "Nutation":
        """Convert a native nutation result (``NutationMode``, ``NutationResult``, ``NutationFit``).

        The exact model's and the modal model's ``frequency`` is ``|Im s|``
        with a ``direction``; the fit's too (its ``signed_frequency`` is the
        sign convention above).
        """
        f = float(native.frequency)
        d = getattr(native, "direction", "prograde")
        signed = 0.0 if d == "divergent" else (-abs(f) if d == "retrograde" else abs(f))
        g = getattr(native, "growth_rate", None)
        s = getattr(native, "s", None)
        if s is None and g is not None:  # the root from its parts (Im s = |frequency| >= 0)
            s = complex(float(g), abs(f))
        return cls(signed_frequency=signed, growth_rate=None if g is None else float(g),
                   s=None if s is None else complex(s),
                   frequency_uncertainty=getattr(native, "frequency_uncertainty", None),
                   growth_rate_uncertainty=getattr(native, "growth_rate_uncertainty", None),
                   note=getattr(native, "message", "") or "",
                   ambiguous=bool(getattr(native, "ambiguous", False)),
                   candidates=[complex(getattr(c, "s", c)) for c in (getattr(native, "candidates", None) or [])])

    def components(self) -> dict:
        """``frequency`` (signed, rad/s) and ``growth rate`` (1/s)."""
        return {"frequency": float(self.signed_frequency),
                "growth rate": None if self.growth_rate is None else float(self.growth_rate)}


@dataclass
class Limits:
    """The critical values of a parameter path in a range.

    Attributes
    ----------
    path : str
        spinstab parameter path (e.g. "spin_rate").
    critical : list of float
        Critical values, ascending, SI units of the parameter.
    stable_intervals : list of (float, float) or None
    """

    path: str
    critical: list
    stable_intervals: list | None = None


@dataclass
class DecoupledFrequencies:
    """The decoupled frequencies of one rod in one plane (hub spinning about a fixed axis).

    Attributes
    ----------
    rod : int
    plane : str
        "meridian" or "equatorial".
    frequencies : list of float
        Body-frame frequencies, rad/s, ascending.
    """

    rod: int
    plane: str
    frequencies: list

    @classmethod
    def of(cls, native: dict) -> "DecoupledFrequencies":
        """From a model's ``{"rod", "plane", "frequencies"}`` dict."""
        return cls(int(native["rod"]), str(native["plane"]), [float(f) for f in native["frequencies"]])
