"""Result types shared by the models (one definition, the same JSON contract)."""

from __future__ import annotations

from dataclasses import dataclass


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
