"""Exceptions raised by spinstab.

Every error a user can cause carries the configuration key and, when the
system came from a file, the file name, so that the command line can print
one line that says where and why, and exit with status 2.
"""

from __future__ import annotations


class SpinstabError(Exception):
    """Base class of all spinstab errors."""


class ConfigError(SpinstabError, ValueError):
    """Invalid system description.

    Parameters
    ----------
    key : str
        Dotted key of the offending entry, e.g. ``"rods[1].length"``; empty
        for an error of the whole file.
    reason : str
        What is wrong and, where possible, what would be valid.
    source : str, optional
        File the description was read from.
    """

    def __init__(self, key: str, reason: str, source: str | None = None):
        self.key = key
        self.reason = reason
        self.source = source
        super().__init__(self._text())

    def _text(self) -> str:
        parts = [p for p in (self.source, self.key) if p]
        return ": ".join(parts + [self.reason])

    def with_source(self, source: str) -> "ConfigError":
        """Return a copy of this error that names ``source`` as the file."""
        return ConfigError(self.key, self.reason, source)


class NumericalError(SpinstabError, ArithmeticError):
    """A computation could not deliver a trustworthy number.

    Raised instead of returning a silently wrong value: no convergence, a
    discretisation that cannot resolve the solution, a root too close to a
    pole, a diverging simulation. The message states the settings used.
    """
