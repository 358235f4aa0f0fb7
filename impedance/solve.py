"""One solve: the zeros of det A(s) (Kulla, "Natural Frequencies and Stability").

The reduced characteristic function is

    D(s) = det A_act(s) / (s^2 (s^2 + W^2)^f)

with A_act the active block (6 dofs free, 3 fixed), the structural double
zero at s = 0 removed (Omega3~ and c3 have zero columns at s = 0: a change of
spin rate and an axial drift are neighbouring steady states) and, for free
translation (f = 1), the uniform inertial drift of the whole craft, which is
an exact root at s = +/- jW in the body frame. The poles of det A are the
rods' decoupled frequencies (:func:`decoupled_frequencies`).

Algorithm:

1. Undamped system (every retardation time 0): D(j omega) is real up to a
   constant phase; multiplied by prod (omega_p^2 - omega^2) over the poles in
   the band it is continuous, so its sign changes on a grid (refined
   geometrically around every pole) bracket the roots, which the Illinois
   method refines. A cell where the function keeps its sign but has an
   extremum on the side of zero (derivative signs at the cell's ends) holds
   two close roots or a double one: the extremum is located and the cell
   split there. Roots at a pole (rod modes that do not couple to the hub,
   whose zeros cancel poles of repeated rods) are not reported as roots.
   Real roots s > 0 (divergence of non-symmetric craft) are bracketed the
   same way on the real axis. The grids are evaluated once for all
   decoupled blocks, and all brackets are refined together.
2. Damped system: every undamped root is continued in the damping scale
   0 -> 1 by secant iterations on D in the complex plane (a secant step
   approximates Newton's on log D, which is repelled by poles).
3. The nutation mode (DERIVATION.md, "The nutation mode on both sides of the
   limit"; the rule in :mod:`spinstab.nutation`): below the limit the root
   continued from the rigid-body nutation of the rigid composite as the rods'
   elastic parts are switched on (scale 0 -> 1, poles fixed; steps that jump
   or land on a mode without transverse hub rotation are refused and
   halved); beyond it (K not positive definite) the hub mode that grows
   (damped) or would grow under a small damping on every rod (undamped), the
   one nearest the quasi-static estimate. Growing modes of supercritical
   axial rods are named in ``FrequencyResult.growing_rod_modes``.

Along a parameter (:func:`campbell`, :func:`track_roots`) the roots are
continued from one value to the next (Newton starts from extrapolated slopes,
the decoupled frequencies followed, poles a root comes close to probed and
factored out, the nutation pair followed through the origin at a stability
limit), with periodic full solves merged in.

Known limitation: two roots closer than one scan cell whose extremum is not
on the side of zero at the cell's ends (e.g. a pair 1e-4 apart next to a
pole of several equal rods) can still be missed by a single full solve; the
continuation along a parameter keeps such a pair once it has been found.
"""

from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np

from .. import nutation as _nut
from ..errors import ConfigError, NumericalError
from ..derived import rigid_nutation_root
from ..results import Root
from ..system import RADIAL
from .characteristic import (CharacteristicFunction, _BlockDeterminants, _phase, _Scaled, _transverse_share, hub_null_vector,
                             decoupled_blocks, nutation_direction)
from .kernels import _band_grid, _clusters, _derivative_sign_cells, _illinois, _origin_pair, _plain, _secant
from .model import ImpedanceModel, stability
from .poles import _damped_axial_pole, decoupled_frequencies
from .types import FrequencyResult, NutationMode


def _band(max_frequency, who):
    try:
        w = float(max_frequency)
    except (TypeError, ValueError):
        raise ConfigError("max_frequency", f"{who}: must be a number, got {max_frequency!r}") from None
    if not np.isfinite(w) or w <= 0:
        raise ConfigError("max_frequency", f"{who}: must be finite and > 0 rad/s, got {max_frequency!r}")
    return w


def _would_grow(system, undamped, s) -> np.ndarray:
    """Whether undamped roots s would grow under a small damping on every rod (bool array).

    First-order perturbation of each root by a retardation time tau = 1e-6/W on
    every rod: ds = -(y^H dA v)/(y^H A'(s) v) with v, y the null vectors of the
    undamped A(s). Re ds > 0 marks a mode of negative energy (Krein signature):
    the nutation beyond the limit or a supercritical rod's mode
    (DERIVATION.md, "The nutation mode on both sides of the limit").
    """
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    if s.size == 0 or not system.rods:
        return np.zeros(s.size, dtype=bool)
    W = system.spin_rate
    tau = 1e-6 / W
    test = ImpedanceModel(replace(system, rods=tuple(replace(r, damping=tau) for r in system.rods)))
    A = undamped.active(s)
    u, _, vh = np.linalg.svd(A)
    v, y = vh[:, -1, :].conj(), u[:, :, -1].conj()
    h = 1e-6 * np.maximum(np.abs(s), 1e-3 * W)
    dA = (undamped.active(s + h) - undamped.active(s - h)) / (2 * h)[:, None, None]
    dT = test.active(s) - A
    ds = -np.einsum("ri,rij,rj->r", y, dT, v) / np.einsum("ri,rij,rj->r", y, dA, v)
    return ds.real > 1e-3 * tau * np.maximum(np.abs(s), 1e-3 * W) ** 2


class RootFinder:
    """Roots of D(s) for one system; see the module docstring."""

    def __init__(self, system, max_frequency: float | None = None):
        self.system = system
        self.W = system.spin_rate
        self.undamped = ImpedanceModel(system, damping_scale=0.0)
        self.damped = ImpedanceModel(system)
        self.damped_any = any(r.damping > 0 for r in system.rods)
        self.blocks = decoupled_blocks(self.undamped)
        self.root_blocks = []
        wr = self.rigid_nutation_frequency()
        self.max_frequency = float(max_frequency) if max_frequency else float(
            max(3.0 * self.W, 2.0 * abs(wr)))
        self.decoupled = self._covering_decoupled()
        self.poles = sorted(f for d in self.decoupled for f in d["frequencies"])
        self._pole_array = np.array(self.poles, dtype=float)
        self._damped_pole_cache = {}
        self._poles_near_cache = {}

    #: the decoupled frequencies of every rod and plane are listed up to this multiple of the
    #: band (at least three per plane): every pole in the band is known to the scan, the
    #: tracker and the certificate, also after the poles of a sweep have moved down a little
    POLE_COVER = 1.5

    def _covering_decoupled(self):
        """Decoupled frequencies per rod and plane, enough of them to pass POLE_COVER x the band.

        A fixed three per plane missed the fourth radial poles of long wire booms
        (SciSpin-1 at 0.3 rad/s with a 3 rad/s band): the roots beside them were
        not found.
        """
        count = 3
        while True:
            dec = decoupled_frequencies(self.system, count=count, model=self.undamped)
            lowest_top = min(max(d["frequencies"]) for d in dec) if dec else np.inf
            if lowest_top >= self.POLE_COVER * self.max_frequency or count >= 200:
                return dec
            count = max(count + 1, int(np.ceil(count * 1.5)))

    def rigid_nutation_frequency(self) -> complex:
        """Nutation root of the rigid composite with rotors, rad/s (:func:`spinstab.derived.rigid_nutation_root`).

        s = j W sqrt(det K_rigid / det J_transverse), K_rigid the margin matrix
        of the rigid composite with rotors; the positive real s for an indefinite K.
        """
        return rigid_nutation_root(self.system)

    # -- undamped roots ---------------------------------------------------------------

    def _real_values(self, v, s, which, on_axis):
        """The real scan function of the undamped blocks from D values v at s (1-d arrays).

        D(j omega) times its constant phase, times prod (1 - omega^2/omega_p^2) over
        all poles: continuous through the poles. ``which``: block index per point.
        """
        phase = np.array([_phase(D.n, len(D.divided)) for D in self._dets.D])[which]
        v = v * np.where(on_axis, phase, 1.0)
        w2 = -(s * s).real
        poles = self._pole_array
        fac = np.prod((poles[None, :] ** 2 - w2[:, None]) / poles[None, :] ** 2, axis=1) if poles.size else 1.0
        # exactly at a pole D is infinite; the pole factors make f vanish there when the pole
        # list counts the pole more often than this block's determinant has it (such a zero is
        # an uncoupled rod mode, dropped by the caller), and only then is a pole approached
        return np.where(np.isfinite(v), (v * fac).real, 0.0)

    def undamped_roots(self):
        """Roots of the undamped system (list of complex); ``self.root_blocks`` their blocks.

        DERIVATION.md, "Root finding (solve.py, tracking.py)": undamped scan, blocks, real axis.

        The scan grids (imaginary axis, refined around every pole, and the
        real axis) are evaluated once for all decoupled blocks; brackets and
        touching candidates of all blocks are refined together.
        """
        self._dets = _BlockDeterminants(self.undamped, self.blocks)
        # real roots s > 0 (divergence) need an unstable system: where K > 0 and no rod is
        # supercritical (Kulla's criterion) the undamped roots are all on the imaginary axis
        K = self.undamped.margin_matrix()
        real_axis = not (np.linalg.eigvalsh(K)[0] > 0 and not self.undamped.supercritical_rods())
        grids = []
        for on_axis in (True, False) if real_axis else (True,):
            # (the real axis, where divergence roots are few and far apart, on a coarser grid)
            grids.append((on_axis, _band_grid(self.poles, self.max_frequency) if on_axis
                          else _band_grid([], self.max_frequency, 200)))
        out, blocks = self._scan(grids, range(len(self.blocks)))
        order = np.argsort([abs(r) for r in out], kind="stable")
        self.root_blocks = [blocks[i] for i in order]
        return [out[i] for i in order]

    def window_roots(self, block_index, lo, hi, known=()):
        """Undamped roots j omega of one block with lo < omega < hi (rad/s), and the scan's grid.

        DERIVATION.md, "Root finding (solve.py, tracking.py)": window solves. The
        full solve's scan (:meth:`undamped_roots`) restricted to one block and to
        the points of its own imaginary-axis grid inside (lo, hi) (above the band:
        the grid of a band reaching POLE_COVER x higher). ``known``: roots of the
        block already converged (complex, Im > 0); a scan cell holding exactly the
        roots it needs of them (one for a sign change, two for an extremum on the
        side of zero) is not refined, the others (an extremum cell split at its
        extremum, Illinois to 1e-9) are polished by secant iterations on the
        block's D from the cell's regula falsi point (to 1e-12, as a continued
        root). Returns (roots: ``known`` plus the new ones, complex;
        grid, rad/s), or (None, grid) where a new root cannot be placed (a
        touching double root, a polish leaving its cell).
        """
        if not hasattr(self, "_dets"):
            self._dets = _BlockDeterminants(self.undamped, self.blocks)
        grid = _band_grid(self.poles, self.max_frequency)
        if hi > self.max_frequency:
            above = _band_grid(self.poles, self.POLE_COVER * self.max_frequency)
            grid = np.concatenate([grid, above[above > self.max_frequency]])
        grid = grid[(grid > lo) & (grid < hi)]
        known = [complex(z) for z in known]
        if grid.size < 2:
            return known, grid
        eta = 1e-7
        bi = block_index
        s = 1j * grid
        both = np.concatenate([s, s * (1 + eta)])
        D = self._dets.D[bi]
        with np.errstate(divide="ignore", invalid="ignore"):
            raw = D.from_matrix(both, self.undamped.active(both))
        fb = self._real_values(raw, both, np.full(both.size, bi), True)
        f, fp = fb[:grid.size], (fb[grid.size:] - fb[:grid.size]) / (eta * grid)
        self._check_real(raw[:grid.size], grid)
        kw = np.array([abs(z.imag) for z in known])
        poles = self._pole_array

        def held(i):
            return int(np.sum((kw > grid[i]) & (kw <= grid[i + 1])))

        def at_pole(a, b):
            return poles.size and np.any((np.abs(a - poles) <= 1e-9 * poles) & (np.abs(b - poles) <= 1e-9 * poles))

        brackets = [(grid[i], grid[i + 1], f[i], f[i + 1]) for i in np.nonzero(f[:-1] * f[1:] < 0)[0]
                    if held(i) != 1 and not at_pole(grid[i], grid[i + 1])]
        cells = [i for i in _derivative_sign_cells(f, fp) if held(i) != 2]
        g = lambda x, idx: self._real_values(self._dets(1j * x, np.full(x.size, bi)), 1j * x,
                                             np.full(x.size, bi), True)
        if cells:
            def gp(x, idx):
                v = g(np.concatenate([x, x * (1 + eta)]), None)
                return (v[x.size:] - v[:x.size]) / (eta * x)
            xe = _illinois(gp, grid[cells], grid[np.array(cells) + 1], fp[cells], fp[np.array(cells) + 1], xtol=1e-9)
            fe = g(xe, None)
            for i, x, fx in zip(cells, xe, fe):
                if fx * f[i] < 0:
                    brackets += [(grid[i], x, f[i], fx), (x, grid[i + 1], fx, f[i + 1])]
                elif abs(fx) <= 1e-9 * min(abs(f[i]), abs(f[i + 1])):
                    return None, grid  # a double root: the full solve handles it
        new = []
        if brackets:
            a, b = np.array([q[0] for q in brackets]), np.array([q[1] for q in brackets])
            fa, fbr = np.array([q[2] for q in brackets]), np.array([q[3] for q in brackets])
            # the regula falsi point of each cell and a point 1e-6 of the cell towards its
            # other end start the secant polish on D
            x = a - fa * (b - a) / (fbr - fa)
            z0 = 1j * x
            Dj = lambda z, idx: self._dets(z, np.full(z.size, bi))
            z, ok = _secant(Dj, z0, z0 + 1e-6j * (b - a), tol=1e-12, maxit=20)
            w = np.abs(z.imag)
            if not ok.all() or np.any((w < a) | (w > b)):
                return None, grid
            for zk in z:
                if np.any(np.abs(abs(zk.imag) - poles) <= 1e-9 * abs(zk.imag)):
                    continue  # an uncoupled rod mode cancelling a repeated pole
                if all(abs(zk - q) > 1e-7 * abs(zk) for q in known + new):
                    new.append(complex(zk))
        return known + new, grid

    def _scan(self, grids, block_ids):
        """Sign changes and touching extrema of the real scan function on ``grids``, refined.

        ``grids``: list of (on_axis, grid of omega or sigma, rad/s); ``block_ids``:
        the blocks (indices into ``self.blocks``) scanned. Returns (roots, their blocks),
        per block and axis in ascending order.
        """
        eta = 1e-7  # relative step of the one-sided derivative
        brackets, cells = [], []
        for on_axis, grid in grids:
            if not grid.size:
                continue
            s = 1j * grid if on_axis else grid + 0j
            both = np.concatenate([s, s * (1 + eta)])
            A = self.undamped.active(both)
            for bi in block_ids:
                D = self._dets.D[bi]
                with np.errstate(divide="ignore", invalid="ignore"):
                    raw = D.from_matrix(both, A)
                fb = self._real_values(raw, both, np.full(both.size, bi), on_axis)
                f, fp = fb[:grid.size], (fb[grid.size:] - fb[:grid.size]) / (eta * grid)
                if on_axis:
                    self._check_real(raw[:grid.size], grid)
                for i in np.nonzero(f[:-1] * f[1:] < 0)[0]:
                    brackets.append((bi, on_axis, grid[i], grid[i + 1], f[i], f[i + 1]))
                # two close roots in one cell, or a double root (degenerate pairs of symmetric
                # craft touch zero): an extremum of f inside a cell, on the side of zero
                for i in _derivative_sign_cells(f, fp):
                    cells.append((bi, on_axis, grid[i], grid[i + 1], f[i], f[i + 1], fp[i], fp[i + 1]))

        def g_of(items):
            blk = np.array([it[0] for it in items], dtype=int)
            axis = np.array([it[1] for it in items], dtype=bool)

            def g(x, idx):
                s = np.where(axis[idx], 1j * x, x + 0j)
                return self._real_values(self._dets(s, blk[idx]), s, blk[idx], axis[idx])
            return g

        touching = []
        if cells:
            g = g_of(cells)

            def gp(x, idx):
                v = g(np.concatenate([x, x * (1 + eta)]), np.concatenate([idx, idx]))
                return (v[x.size:] - v[:x.size]) / (eta * x)

            # the extremum: a zero of the derivative, bracketed by the cell (to 1e-9: the one-sided
            # difference itself places it only to ~eta / 2 = 5e-8)
            xe = _illinois(gp, [c[2] for c in cells], [c[3] for c in cells], [c[6] for c in cells],
                           [c[7] for c in cells], xtol=1e-9)
            fe = g(xe, np.arange(len(cells)))
            for c, x, fx in zip(cells, xe, fe):
                bi, ax, a, b, fa, fb = c[:6]
                if fx * fa < 0:  # two simple roots, one on each side of the extremum
                    brackets += [(bi, ax, a, x, fa, fx), (bi, ax, x, b, fx, fb)]
                elif abs(fx) <= 1e-9 * min(abs(fa), abs(fb)):
                    touching.append((bi, ax, x))
        # a sign change across a pole (within 1e-9) is an uncoupled rod mode cancelling a
        # repeated pole: dropped below anyway, not refined
        poles = self._pole_array
        brackets = [b for b in brackets if not (b[1] and poles.size and np.any(
            (np.abs(b[2] - poles) <= 1e-9 * poles) & (np.abs(b[3] - poles) <= 1e-9 * poles)))]
        crossing = []
        if brackets:
            # to round-off for an undamped system (final roots); a damped system's roots
            # are only the starts of the damping continuation (solved there to 1e-14): 1e-9
            xs = _illinois(g_of(brackets), [b[2] for b in brackets], [b[3] for b in brackets],
                           [b[4] for b in brackets], [b[5] for b in brackets],
                           xtol=1e-9 if self.damped_any else 1e-15)
            crossing = [(b[0], b[1], x) for b, x in zip(brackets, xs)]
        out, blocks = [], []
        for bi in block_ids:
            for on_axis in (True, False):
                # a double root split by round-off gives two sign changes and may also be seen
                # touching: cluster, and count a touching cluster twice
                cr = [x for b, ax, x in crossing if b == bi and ax == on_axis]
                to = [x for b, ax, x in touching if b == bi and ax == on_axis]
                for x, mult in _clusters(cr, to):
                    if on_axis and np.any(np.abs(x - self._pole_array) <= 1e-9 * x):
                        continue  # an uncoupled rod mode cancelling a repeated pole
                    out += [1j * x if on_axis else x + 0j] * mult
                    blocks += [self.blocks[bi]] * mult
        return out, blocks

    def _check_real(self, raw, grid):
        """det A(j omega) of the undamped system must be real up to its phase (round-off)."""
        far = np.ones(grid.size, bool)
        for p in self.poles:
            far &= np.abs(grid - p) > 1e-6 * p
        ok = far & np.isfinite(raw)
        ratio = np.abs(raw.imag[ok]) / np.maximum(np.abs(raw[ok]), 1e-300)
        if ratio.size and ratio.max() > 1e-7:
            raise NumericalError("det A(j omega) of the undamped system is not real: "
                                 f"{ratio.max():.2e} relative at {grid[ok][np.argmax(ratio)]:.6g} rad/s")

    # -- continuation ----------------------------------------------------------------------

    def _pole_table(self):
        """(undamped frequency, rod index in model.rods, plane) of every decoupled frequency."""
        table = []
        for entry, (rod_i, _) in zip(self._decoupled_by_rod(), enumerate(self.damped.rods)):
            for plane, freqs in entry:
                table += [(f, rod_i, plane) for f in freqs]
        return table

    def _damped_pole(self, wp, rod_i, plane):
        """The damped decoupled root s (rad/s, Im >= 0) of an undamped decoupled frequency wp."""
        key = (wp, rod_i, plane)
        if key in self._damped_pole_cache:
            return self._damped_pole_cache[key]
        kind, fr, solver, _, _ = self.damped.rods[rod_i]
        if kind == RADIAL:
            sp = self.W * solver.damped_pole(wp / self.W, plane)
        else:
            sp = _damped_axial_pole(fr, self.W, fr.rod.damping, 1j * wp)
        self._damped_pole_cache[key] = sp
        return sp

    def _decoupled_by_rod(self):
        by_rod = {}
        for d in self.decoupled:
            by_rod.setdefault(d["rod"], []).append((d["plane"], d["frequencies"]))
        return [by_rod[i] for i in sorted(by_rod)]

    @staticmethod
    def _pole_orders(D, wps, sides):
        """Effective orders of the poles of the undamped D at j wps (0: not a pole), probed on one side each.

        One evaluation of D at 1e-9 and 1e-8 (relative) off each frequency: |D| grows by a
        factor 10^k between them for a pole of order k.
        """
        wps, sides = np.asarray(wps, dtype=float), np.asarray(sides, dtype=float)
        v = np.abs(D(1j * np.concatenate([wps * (1 + sides * 1e-9), wps * (1 + sides * 1e-8)])))
        return [int(round(k)) for k in np.log10(v[:wps.size] / v[wps.size:])]

    def pole_near(self, r, block=None):
        """The decoupled frequency within 2% of the undamped root r that is a pole of its block.

        Returns (wp, rod index, plane, order k) or None. A block sees only some
        rod planes (the c3 block, e.g., only meridian modes): the order of the
        pole in the block's determinant is probed (0: not a pole there).
        """
        for wp, i, plane, k in self.poles_near(r, block):
            if k >= 1:
                return wp, i, plane, k
        return None

    def poles_near(self, r, block=None, rtol=0.02):
        """Every decoupled frequency within ``rtol`` of the undamped root r, nearest first.

        List of (wp, rod index, plane, order k of the pole in the block's determinant).
        """
        key = (complex(r), None if block is None else tuple(block), rtol)
        if key in self._poles_near_cache:  # (the tracker asks again for the roots solve() handled)
            return self._poles_near_cache[key]
        near = sorted({(wp, i, plane) for wp, i, plane in self._pole_table() if abs(1j * wp - r) <= rtol * abs(r)},
                      key=lambda q: (abs(1j * q[0] - r), q[1], q[2]))  # ties (equal rods): lowest index
        out = []
        if near:
            undampedD = CharacteristicFunction(self.undamped, block=block)
            orders = self._pole_orders(undampedD, [wp for wp, _, _ in near],
                                       [-1.0 if r.imag > wp else 1.0 for wp, _, _ in near])
            out = [(wp, i, plane, k) for (wp, i, plane), k in zip(near, orders)]
        self._poles_near_cache[key] = out
        return out

    def _near_pole(self, r, block=None, steps=8, first=None):
        """Continue an undamped root lying close to a pole: the pole is factored out of D.

        ``first``: the result of step 1 already computed (by the vectorised
        pass of :meth:`continue_in_damping`): (pole data, x, converged).
        """
        if first is None:
            found = self.pole_near(r, block)
            if found is None:
                return None, False
            # the damped poles are computed only for the frequencies this close to a root
            wp, i, plane, k = found
            sp = self._damped_pole(wp, i, plane)
            # 1. one solve at full damping with the exact damped pole factored out, from the
            #    damped pole shifted as the undamped root is shifted from its pole
            full = CharacteristicFunction(self.damped, block=block)
            guess = sp + (r - 1j * wp)
            x, ok = _secant(_plain(lambda z: full(z) * ((z - sp) / self.W) ** k), guess,
                            guess + 1e-3 * (r - 1j * wp))
        else:
            (wp, k, sp), x, ok = first
            guess = sp + (r - 1j * wp)
        if ok and abs(x - sp) > 1e-3 * abs(r - 1j * wp) and abs(x - guess) <= 0.5 * abs(sp - 1j * wp) + abs(r - 1j * wp):
            return x, True
        # 2. continue in the damping scale alpha, the damped pole following alpha linearly
        #    (first order in the retardation times) and factored out at each step
        x = r
        ok = True
        for alpha in np.linspace(0, 1, steps + 1)[1:]:
            D = CharacteristicFunction(ImpedanceModel(self.system, damping_scale=alpha), block=block)
            sp_a = 1j * wp + alpha * (sp - 1j * wp)

            def Dp(z, idx, D=D, sp_a=sp_a):
                return D(z) * ((z - sp_a) / self.W) ** k

            x, ok = _secant(Dp, x, x + 1e-3 * (r - 1j * wp))
            if not ok or abs(x - sp_a) <= 1e-3 * abs(r - 1j * wp):
                break
        else:
            return x, ok
        # 3. a root within 1e-5 of its pole is a rod mode the hub barely feels: its damped
        #    value is the damped pole shifted as the undamped root is (error ~ that shift)
        if abs(r - 1j * wp) <= 1e-5 * abs(r):
            return guess, True
        return x, False

    def continue_in_damping(self, s_undamped, blocks=None, steps=8):
        """Follow undamped roots (array) to the configured damping; returns (s, converged).

        DERIVATION.md, "Root finding (solve.py, tracking.py)": damping.

        ``blocks``: the decoupled block of each root (the damping keeps the
        symmetry, so each root is followed on its block's determinant). One
        secant solve at full damping first, for the roots of all blocks
        together (light damping moves roots little), accepted where it moves
        less than a quarter of the distance to the nearest other root or pole;
        the others are stepped up in damping. Roots within 2% of a pole are
        continued with the (damped) pole factored out.
        """
        s0 = np.atleast_1d(np.asarray(s_undamped, dtype=complex))
        if blocks is None:
            blocks = [tuple(self.undamped.dofs)] * s0.size
        if not self.damped_any or not s0.size:
            return s0, np.ones(s0.shape, bool)
        block_list = sorted(set(blocks))
        which = np.array([block_list.index(b) for b in blocks], dtype=int)
        poles = self._pole_array
        if poles.size:
            dpole = np.min(np.abs(s0[:, None] - 1j * poles[None, :]), axis=1)
            near = (dpole < 0.02 * np.abs(s0)) & (np.abs(s0.real) == 0)
        else:
            near = np.zeros(s0.shape, bool)
        out, ok = np.empty_like(s0), np.zeros(s0.shape, bool)
        starts = {}
        for i in np.nonzero(near)[0]:
            found = self.pole_near(s0[i], blocks[i])
            if found is None:
                near[i] = False  # no pole of this block nearby: the regular path
            else:
                wp, ri, plane, k = found
                starts[i] = (wp, k, self._damped_pole(wp, ri, plane))
        far = np.nonzero(~near)[0]
        idx = np.array(sorted(starts), dtype=int)
        # one secant solve at full damping for all roots together: the far ones from their
        # undamped values, those next to a pole (step 1 of _near_pole) from the damped pole
        # shifted as the undamped root is shifted from its pole, with the pole factored out
        kk = np.zeros(s0.shape)
        sp = np.zeros(s0.shape, dtype=complex)
        x0, x1 = s0.copy(), s0 * (1 + 1e-6) + 1e-9 * self.W
        for i in idx:
            wp, k, spi = starts[i]
            kk[i], sp[i] = k, spi
            x0[i] = spi + (s0[i] - 1j * wp)
            x1[i] = spi + (s0[i] - 1j * wp) * (1 + 1e-3)
        dets = _BlockDeterminants(self.damped, block_list)

        def f(z, j):
            v = dets(z, which[j])
            h = kk[j] > 0
            if h.any():
                v[h] = v[h] * ((z[h] - sp[j][h]) / self.W) ** kk[j][h]
            return v

        xs, oks = _secant(f, x0, x1)
        for i in idx:
            out[i], ok[i] = self._near_pole(s0[i], blocks[i], first=(starts[i], xs[i], oks[i]))
        if not far.size:
            return out, ok
        t0, wf = s0[far], which[far]
        # a root may move by at most a quarter of its distance to the nearest other root of
        # its block (undamped roots; those of other blocks cannot be reached, each root being
        # solved on its block's determinant) or pole in one solve, or it may have jumped to a
        # neighbour (a double root's partner, within 1e-8, moves with it and does not count)
        def separation(x, b):
            others = np.concatenate([s0[which == b], 1j * poles])
            return max(np.min(np.abs(others[np.abs(others - x) > 1e-8 * abs(x)] - x), initial=abs(x)),
                       1e-6 * self.W)

        sep = np.array([separation(x, b) for x, b in zip(t0, wf)])
        full = dets
        t, tok = xs[far], oks[far]
        good = tok & (np.abs(t - t0) <= 0.25 * sep)
        # Where the test failed: a pole that is not one of the block's (order 0: the
        # Omega3~ block, e.g., sees no meridian modes) cannot disturb the root (probed);
        # and a neighbour root of the block that the damping moved alike is not a risk:
        # a jump to it, or a swap with it, changes their difference by about their
        # separation, so the difference may change by at most a quarter of it
        damped = np.full(s0.shape, np.nan + 0j)
        damped[idx], damped[far] = np.where(ok[idx], out[idx], np.nan), np.where(tok, t, np.nan)
        for m in np.nonzero(tok & ~good)[0]:
            x, d, b = t0[m], abs(t[m] - t0[m]), wf[m]
            reach = 4.0 * d / abs(x)
            if x.real != 0 or reach >= 0.5:
                continue
            quiet = np.array([wp for wp, _, _, k in self.poles_near(x, block_list[b], rtol=reach) if k == 0])
            live = poles[~np.any(np.abs(poles[:, None] - quiet[None, :]) <= 1e-9 * quiet[None, :], axis=1)]
            if np.min(np.abs(1j * live - x), initial=np.inf) * 0.25 < d:
                continue
            close = np.nonzero((which == b) & (np.abs(s0 - x) < 4.0 * d) & (np.abs(s0 - x) > 1e-8 * abs(x)))[0]
            gap = s0[close] - x
            good[m] = bool(np.all(np.abs((damped[close] - t[m]) - gap) <= 0.25 * np.abs(gap)))
        n_steps = steps
        while not good.all():
            bad = np.nonzero(~good)[0]
            u = t0[bad]
            moved_ok = np.ones(u.shape, bool)
            for alpha in np.linspace(0, 1, n_steps + 1)[1:]:
                D = full if alpha == 1 else _BlockDeterminants(
                    ImpedanceModel(self.system, damping_scale=alpha), block_list)
                u1, uok = _secant(lambda z, idx, D=D: D(z, wf[bad][idx]), u, u * (1 + 1e-6) + 1e-9 * self.W)
                moved_ok &= np.abs(u1 - u) <= 0.25 * sep[bad]
                u = u1
            t[bad], tok[bad] = u, uok
            if moved_ok.all() or n_steps >= 256:
                break
            n_steps *= 4
        out[far], ok[far] = t, tok
        return out, ok

    @functools.cached_property
    def undamped_stability(self):
        """:func:`stability` of the system on the undamped model (computed once per finder)."""
        return stability(self.system, model=self.undamped)

    def defining_nutation_root(self):
        """The undamped root that carries the nutation's name in a full solve (rad/s, complex).

        DERIVATION.md, "The nutation mode on both sides of the limit". Below the limit
        (K > 0, every rod subcritical) the root reached from s = 0 at the critical hub
        inertia (:func:`spinstab.branch.critical_branch`: continuous through the limit, where
        it is at the origin), where that branch is followed; otherwise, and beyond the limit,
        the homotopy from the rigid craft (:meth:`nutation_root`).
        """
        block = next(b for b in self.blocks if 0 in b)
        _, found = _critical_root(self.undamped, block, self.undamped_stability, self.system, 1e-10)
        return complex(0.0, found[0]) if found is not None else self.nutation_root()

    def nutation_root(self, steps=4):
        """Continue the rigid-body nutation root in the elastic scale 0 -> 1 (undamped).

        DERIVATION.md, "Root finding (solve.py, tracking.py)": nutation; which root carries the name:
        "The nutation mode on both sides of the limit".

        The rods' elastic parts are switched on gradually (poles stay fixed),
        from steps of 1/``steps`` with a linear predictor, each root solved to
        1e-7 (it identifies an undamped root; :meth:`solve` refines it where it
        is not among them). A step is accepted when the secant
        solve converges and the mode stays a transverse rotation of the hub
        (share >= 5%: not a spin-rate, axial or translation mode of a
        decoupled subsystem crossing its path); otherwise the step is halved.
        The size of the jump from the prediction is not limited: the path can
        pass through the origin (the pair +/- j omega meets and leaves as
        +/- sigma at an intermediate elastic scale, e.g. the six-rod benchmark
        craft), where a continuation in s cannot follow it smoothly.
        """
        s = self.rigid_nutation_frequency()
        if abs(s) < 1e-12 * self.W:
            s = 1e-6j * self.W
        reach = min([self.W] + [p for p in self.poles if p > 0])  # D is analytic for |s| below
        g, dg = 0.0, 1.0 / steps
        g_prev, s_prev = None, None
        jumped = False
        while g < 1.0:
            g1 = min(1.0, g + dg)
            D = CharacteristicFunction(self.undamped, elastic_scale=g1)
            # to 1e-7: the result identifies one of the undamped roots (or is refined by solve())
            tol = 1e-7
            # linear predictor: carries the root across a crossing with a root of a
            # decoupled subsystem (there the secant alone may take either branch)
            guess = s if g_prev is None else s + (s - s_prev) * (g1 - g) / (g - g_prev)
            # near the origin (the path can pass through it: the pair meets on the real axis)
            # the start is the pair's zero of D in a disk that holds nothing else (radius 3x
            # the moduli, at most half the nearest pole or W; other roots there: no estimate)
            rho = 3.0 * max(abs(s), abs(guess))
            if rho <= 0.5 * reach:
                near = _origin_pair(D, rho)
                guess = guess if near is None else near
            s1, ok = _secant(_plain(D), guess, guess * (1 + 1e-6) + 1e-9j * self.W, tol=tol)
            if ok:
                ok = hub_null_vector(s1, _Scaled(self.undamped, g1))[1] >= 0.05
            if ok:
                g_prev, s_prev, g, s = g, s, g1, s1
                dg = min(2 * dg, 0.25)
                jumped = False
            elif dg > 1e-4:
                dg /= 2
            elif not jumped:
                dg, jumped = 0.02, True   # step over the crossing with the predictor
            else:
                raise NumericalError(f"nutation root lost in the continuation from the rigid body at "
                                     f"elastic scale {g:.3g} (last s = {s:.6g})")
        return s

    def participation(self, s, model) -> np.ndarray:
        """Hub transverse-rotation participation of the modes at roots s (array; 0..1-ish).

        ``|y^T G v| / |y^T A'(s) v|`` (v, y the right and left null vectors of
        A(s), G the rigid composite's inertia metric diag(I1, I2, I3, M, M, M),
        A' = dA/ds: exactly 1 for a rigid-body mode, small for a rod-dominated
        one), times the share of (Omega1, Omega2) in v's kinetic metric.
        """
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        A = model.active(s)
        u, _, vh = np.linalg.svd(A)
        v, y = vh[:, -1, :].conj(), u[:, :, -1].conj()
        mp = self.system.mass_properties
        G = np.array([mp.inertia[0, 0], mp.inertia[1, 1], mp.inertia[2, 2]] + [mp.mass] * 3)[list(model.dofs)]
        h = 1e-6 * np.maximum(np.abs(s), 1e-3 * self.W)
        dA = (model.active(s + h) - model.active(s - h)) / (2 * h)[:, None, None]
        P = np.abs(np.einsum("ri,i,ri->r", y, G, v)) / np.maximum(
            np.abs(np.einsum("ri,rij,rj->r", y, dA, v)), 1e-300)
        metric = G * np.abs(v) ** 2
        return P * (metric[:, 0] + metric[:, 1]) / metric.sum(axis=1)

    def would_grow(self, s) -> np.ndarray:
        """Whether undamped roots s would grow under a small damping on every rod (bool array).

        :func:`_would_grow` with this finder's undamped model.
        """
        return _would_grow(self.system, self.undamped, s)

    def _shares(self, s):
        """Transverse hub share of the (undamped) modes at roots s (as :func:`hub_null_vector`)."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        _, sv, vh = np.linalg.svd(self.undamped.active(s))
        out = np.empty(s.size)
        for k in range(s.size):
            cands = [vh[k, -1].conj()]
            if sv.shape[1] > 1 and sv[k, -2] <= 1e-7 * sv[k, 0]:
                cands.append(vh[k, -2].conj())
            out[k] = max(_transverse_share(v, self.undamped) for v in cands)
        return out

    def identify_nutation(self, undamped, s_all, cont_index, share=None):
        """The nutation among the roots (spinstab.nutation.identify with this model's inputs).

        ``share``: the roots' transverse hub shares where the caller has them (default: of
        the undamped modes at ``undamped``).
        """
        st = self.undamped_stability
        unstable = st.margin <= 0.0
        share = self._shares(undamped) if share is None else share
        if self.damped_any:
            growing = s_all.real > 1e-10 * self.W
        elif not unstable and not st.supercritical_rods:
            growing = np.zeros(undamped.size, dtype=bool)  # every mode of positive energy
        else:
            growing = self.would_grow(undamped)
            # a real root (divergence) grows in any case
            growing |= np.abs(undamped.imag) <= 1e-9 * np.abs(undamped) + 1e-300
            growing &= ~((undamped.real < 0) & (np.abs(undamped.imag) <= 1e-9 * np.abs(undamped)))
        est = _nut.quasi_static_nutation(st.margin_matrix, self.system.mass_properties.inertia, self.W)
        return _nut.identify(undamped if not self.damped_any else s_all, share, growing, unstable,
                             continued=cont_index, estimate=est), st

    def solve(self) -> FrequencyResult:
        """All roots in the band, the nutation identified (DERIVATION.md, "Root finding").

        The single place where a full solve's roots become a :class:`FrequencyResult`
        (:meth:`result`).
        """
        if not self.system.rods:
            return self._solve_rigid()
        undamped = np.array(self.undamped_roots(), dtype=complex)
        # the root continued from the rigid-body nutation as the rods' elastic parts are
        # switched on (the nutation below the limit); appended if the scan lacks it
        try:
            cont = self.defining_nutation_root()
            cont = complex(abs(cont.real), abs(cont.imag))
        except NumericalError:
            cont = None
        i_cont = None
        if cont is not None:
            dist = np.abs(undamped - cont) if undamped.size else np.array([np.inf])
            if dist.min() <= 1e-5 * max(abs(cont), 1e-9 * self.W):
                i_cont = int(np.argmin(dist))
            else:
                # not among the scanned roots (e.g. below the scan's lowest frequency): refined
                D = CharacteristicFunction(self.undamped)
                ref, ok = _secant(_plain(D), cont, cont * (1 + 1e-6) + 1e-9j * self.W)
                cont = complex(abs(ref.real), abs(ref.imag)) if ok else cont
                undamped = np.append(undamped, cont)
                self.root_blocks.append(next(b for b in self.blocks if 0 in b))
                i_cont = undamped.size - 1
        if not undamped.size:
            raise NumericalError(f"no root of det A below {self.max_frequency:g} rad/s and the rigid-body "
                                 "nutation could not be continued: raise max_frequency")
        s_all, ok = self.continue_in_damping(undamped, self.root_blocks)
        if not np.all(ok):
            bad = undamped[~ok]
            raise NumericalError(f"root continuation in damping did not converge from s = {bad[:3]}")
        ident, st = self.identify_nutation(undamped, s_all, i_cont)
        self._identified = (undamped, s_all, i_cont)
        return self.result(undamped, s_all, ident, st)

    def renamed_with(self, result, located):
        """Identify the nutation again with the roots the certificate located (certify.py).

        DERIVATION.md, "The nutation mode on both sides of the limit": the rule
        needs every root of the band; a root the scan missed and the certificate
        located (damped values, Im s >= 0) may be the one it names (ProbeSat at
        0.779 rad/s: the growing retrograde nutation 0.16 rad/s, 0.6% from a rod
        mode, had been missed, and the decaying prograde 0.59 rad/s root named).
        Their hub shares are those of the (damped) modes at the located roots.
        Updates ``result`` (kinds, ``nutation``) and, where a located root is
        named, adds it to the roots a sweep continues (``self.found``).
        """
        undamped, s_all, i_cont = self._identified
        loc = np.array([complex(z.real, abs(z.imag)) for z in located], dtype=complex)
        model = self.damped if self.damped_any else self.undamped
        share = np.concatenate([self._shares(undamped), [hub_null_vector(z, model)[1] for z in loc]])
        u_all, d_all = np.concatenate([undamped, loc]), np.concatenate([s_all, loc])
        ident, st = self.identify_nutation(u_all, d_all, i_cont, share=share)
        if ident.index == self.found["nutation"] and not ident.ambiguous and not result.nutation.ambiguous:
            return result
        x = complex(d_all[ident.index].real, abs(d_all[ident.index].imag))
        result.roots = [Root(r.s, "nutation" if abs(r.s - x) <= 1e-12 * abs(x) else "rod") for r in result.roots]
        cands = [[float(d_all[k].real), float(abs(d_all[k].imag))] for k in ident.candidates]
        result.nutation = NutationMode(frequency=x.imag, growth_rate=x.real,
                                       direction=nutation_direction(x, self.damped),
                                       ambiguous=ident.ambiguous, candidates=cands if ident.ambiguous else [],
                                       in_band=bool(x.imag <= self.max_frequency * (1 + 1e-12)))
        if ident.index >= s_all.size:  # a located root: the sweep continues it from here
            f = self.found
            f["s"], f["undamped"] = np.append(f["s"], x), np.append(f["undamped"], x)
            f["blocks"] = list(f["blocks"]) + [next(b for b in self.blocks if 0 in b)]
            f["nutation"] = f["s"].size - 1
        else:
            self.found["nutation"] = ident.index
        return result

    def _solve_rigid(self) -> FrequencyResult:
        """A craft without rods: its one root is the rigid nutation (closed form)."""
        s0 = self.rigid_nutation_frequency()
        s0 = complex(abs(s0.real), abs(s0.imag))
        st = self.undamped_stability
        self.root_blocks = [next(b for b in self.blocks if 0 in b)]
        if abs(s0) <= 1e-12 * self.W:
            # K = 0 (e.g. a bare hub with I1 = I2 = I3): every axis is a steady spin axis
            self.found = {"s": np.array([0j]), "undamped": np.array([0j]), "blocks": list(self.root_blocks),
                          "nutation": 0}
            mode = NutationMode(frequency=0.0, growth_rate=0.0, direction="neutral",
                                in_band=True)
            return FrequencyResult(roots=[Root(0j, "nutation")], nutation=mode, decoupled=self.decoupled,
                                   max_frequency=self.max_frequency)
        ident = _nut.Identification(index=0, candidates=[0])
        return self.result(np.array([s0]), np.array([s0]), ident, st)

    def result(self, undamped, s_all, ident, st) -> FrequencyResult:
        """The FrequencyResult of a full solve (roots, nutation, decoupled frequencies)."""
        i_nut = ident.index
        # the roots as found (before sorting), for tracking them along a parameter (campbell)
        self.found = {"s": s_all, "undamped": undamped, "blocks": list(self.root_blocks), "nutation": i_nut}
        result = [Root(complex(x.real, abs(x.imag)), "nutation" if i == i_nut else "rod")
                  for i, x in enumerate(s_all)]
        nut = result[i_nut]
        in_band = nut.frequency <= self.max_frequency * (1 + 1e-12)
        # the band is respected: the nutation, if above it, is reported (marked) but not listed
        result = [r for r in result if r.frequency <= self.max_frequency * (1 + 1e-12)]
        result.sort(key=lambda r: (r.s.imag, r.s.real))
        cands = [[float(s_all[k].real), float(abs(s_all[k].imag))] for k in ident.candidates]
        mode = NutationMode(frequency=nut.frequency, growth_rate=nut.growth_rate,
                            direction=nutation_direction(nut.s, self.damped),
                            ambiguous=ident.ambiguous, candidates=cands if ident.ambiguous else [],
                            in_band=bool(in_band))
        growing = []
        if st.supercritical_rods:
            growing = [{"s": [float(s_all[k].real), float(abs(s_all[k].imag))],
                        "rods": list(st.supercritical_rods)} for k in ident.growing_other]
        result = FrequencyResult(roots=result, nutation=mode, decoupled=self.decoupled,
                                 max_frequency=self.max_frequency, growing_rod_modes=growing)
        # completeness by the argument principle: located missing roots are added; a list that
        # cannot be reconciled raises NumericalError (certify.py; DERIVATION.md, "Certified completeness")
        from .certify import certified_solve
        return certified_solve(self, result)


def nutation(system) -> NutationMode:
    """The nutation root alone (identified as in :func:`natural_frequencies`), refined to 1e-12.

    DERIVATION.md, "The nutation mode on both sides of the limit": the root
    continued from the rigid composite's nutation in the elastic scale,
    refined on the undamped det A, then continued in damping. Below the limit
    that continuation is followed as a branch of the elastic-scale pencil
    (``homotopy.py``; DERIVATION.md, "The nutation below the limit: the
    homotopy as a pencil branch"), else in steps of g. With every rod
    subcritical exactly one hub mode grows (or, undamped, would grow under
    damping) beyond the limit and none below it, so the continued root is
    the nutation when it is of the expected kind (and, below the limit, has
    a hub share >= 0.5, where the rule of :func:`spinstab.nutation.identify`
    cannot overrule it); otherwise, and with a supercritical rod, the full
    solve decides (:func:`natural_frequencies`).

    Parameters
    ----------
    system : System

    Returns
    -------
    NutationMode
        Frequency (rad/s, body frame, >= 0), growth rate (1/s), direction.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return _nutation(system)


def _nutation_beyond_limit(system, undamped, st, block) -> NutationMode | None:
    """The nutation of a craft beyond its limit, damped on every rod or undamped, without the homotopy.

    DERIVATION.md, "The nutation mode on both sides of the limit", energy: with
    damping on every rod, every rod subcritical and K not positive definite,
    exactly one mode grows (a conjugate pair or a real root) and the
    identification rule names it (the growing candidates, nearest the
    quasi-static estimate: here the only one). Undamped, that mode is the one
    of negative energy (it would grow under a small damping on every rod,
    :func:`_would_grow`; a real root grows in any case), and it is again the
    only one. So a root found from the quasi-static estimate by secant
    iterations on the (damped or undamped) determinant of the nutation's block
    is the nutation when it grows (or would grow) and its mode has a clear
    transverse hub share (>= 0.1, twice the rule's candidate threshold; near
    the threshold the full rule decides). None where any of this does not hold,
    or where only some rods are damped (the caller then continues from the
    rigid body or solves in full).
    """
    W = system.spin_rate
    damped_all = bool(system.rods) and all(r.damping > 0 for r in system.rods)
    undamped_all = bool(system.rods) and all(r.damping == 0 for r in system.rods)
    if not (damped_all or undamped_all):
        return None
    if st.margin > 0.0 or st.supercritical_rods:
        return None
    est = _nut.quasi_static_nutation(st.margin_matrix, system.mass_properties.inertia, W)
    if not np.isfinite(est) or abs(est) <= 1e-9 * W:
        return None
    est = complex(abs(est.real), abs(est.imag))  # (a real pair: the growing one, as the rule compares)
    model = ImpedanceModel(system) if damped_all else undamped
    D = CharacteristicFunction(model, block=block)
    x, ok = _secant(_plain(D), est, est * (1 + 1e-6) + 1e-9j * W)
    if not ok or not np.isfinite(x):
        return None
    x = complex(x.real, abs(x.imag))
    real = abs(x.imag) <= 1e-9 * abs(x)
    if damped_all:
        grows = x.real > 1e-10 * W
    elif real:
        grows = x.real > 0
    else:
        # undamped: on the frequency axis (to round-off of the complex secant), of negative energy
        if abs(x.real) <= 1e-12 * abs(x):
            x = complex(0.0, x.imag)
        grows = bool(_would_grow(system, undamped, x)[0])
    if not grows:
        return None
    v, share = hub_null_vector(x, model)
    if share < 2 * _nut.MIN_SHARE:
        return None
    if real:
        direction, x = "divergent", complex(x.real, 0.0)  # a real root (the full solve's is exactly real)
    else:
        direction = "prograde" if (v[0] * np.conj(v[1])).imag > 0 else "retrograde"
    return NutationMode(frequency=float(x.imag), growth_rate=float(x.real), direction=direction)


def _critical_root(model, block, st, system, tol):
    """(CriticalPencil, (omega*, samples)) of the branch from the critical hub inertia, or (None, None).

    :func:`spinstab.branch.branch_from_critical_inertia` with the exact model's pencil on the
    nutation's block (below the limit only; the march None where the branch is not followed).
    """
    from ..branch import branch_from_critical_inertia
    from .homotopy import CriticalPencil

    return branch_from_critical_inertia(st, system.mass_properties.inertia, system.spin_rate,
                                        lambda delta: CriticalPencil(model, block, delta), tol)


def _nutation_below_limit(system, undamped, st, block, elastic_pencil, w0) -> NutationMode | None:
    """The nutation of a craft below its limit as a pencil branch (homotopy.py, spinstab/branch.py).

    DERIVATION.md, "The nutation below the limit: from the critical hub inertia": the
    branch of the critical-inertia pencil from g = 0 at s = 0; where that branch is not
    followed, the elastic-scale pencil's as follows.

    DERIVATION.md, "The nutation below the limit: the homotopy as a pencil
    branch". Every rod subcritical, K > 0 and the rigid composite's nutation
    on the frequency axis: the homotopy's root is the real eigenvalue branch
    phi(omega) of the pencil (A_r, -E) from phi(omega_rigid) = 0 to 1, found
    by Newton/interpolation steps in omega (one evaluation of A each); with
    damping, the damped pencil's branch continued from there. Accepted under
    the conditions :func:`_nutation` puts on the continued root (a mode with a
    hub share >= 0.5, decaying). None where any step is ambiguous (the caller
    then continues in g with a root solve per step).
    """
    from .homotopy import CriticalPencil, ElasticPencil, damped_branch, nutation_branch

    W = system.spin_rate
    if st.margin <= 0.0 or st.supercritical_rods:
        return None
    damped_any = any(r.damping > 0 for r in system.rods)
    # damped: the undamped root only anchors the damped one (which is refined to 1e-13)
    tol = 1e-4 if damped_any else 1e-13
    critical, found = _critical_root(undamped, block, st, system, tol)
    if found is not None:
        pencil, make = critical, (lambda model: CriticalPencil(model, block, critical.delta))
    elif (pencil := elastic_pencil()) is not None:
        # the branch from the critical inertia not followed: the homotopy from the rigid craft
        found = nutation_branch(pencil, w0, tol=tol)
        make = (lambda model: ElasticPencil(model, block))
    if found is None:
        return None
    w_star, samples = found
    anchor = min(samples, key=lambda x: abs(x["w"] - w_star))
    _, v = pencil.vector(1j * anchor["w"], anchor["g"])  # (the mode at the sample next to the root)
    if v is None or _transverse_share(v, undamped) < 0.5:
        return None
    if damped_any:
        got = damped_branch(make(ImpedanceModel(system)), anchor)
        if got is None:
            return None
        x, v = got
        if not (x.imag > 0 and x.real <= 1e-10 * W):
            return None
    else:
        x = complex(0.0, w_star)
    direction = "prograde" if (v[0] * np.conj(v[1])).imag > 0 else "retrograde"
    return NutationMode(frequency=float(x.imag), growth_rate=float(x.real), direction=direction)


def _nutation_start(system):
    """(undamped model, stability, nutation block, elastic_pencil, omega_r) from one batched evaluation of A.

    A at s = 0 (the margin matrix), at the rigid composite's nutation j omega_r
    (the elastic-scale pencil's first sample, where omega_r > 0 is on the axis) and at
    the two points the block pattern is read at, in one call. ``elastic_pencil()``
    builds that pencil (or returns None where omega_r is not on the axis) when the
    branch from the critical inertia is not followed.
    """
    from .characteristic import PATTERN_POINTS
    from .homotopy import ElasticPencil

    W = system.spin_rate
    undamped = ImpedanceModel(system, damping_scale=0.0)
    s_rig = rigid_nutation_root(system)
    on_axis = bool(s_rig.imag > 0 and abs(s_rig.real) <= 1e-12 * abs(s_rig))
    pts = [0.0] + ([s_rig.imag * 1j] if on_axis else []) + [W * p for p in PATTERN_POINTS]
    M = undamped.matrix(np.array(pts, dtype=complex))
    st = stability(system, model=undamped, A0=M[0])
    idx = np.array(undamped.dofs)
    act = M[:, idx[:, None], idx[None, :]]
    block = next(b for b in decoupled_blocks(undamped, act[-2:]) if 0 in b)

    def elastic_pencil():
        if not (on_axis and 1 in block):
            return None
        pencil = ElasticPencil(undamped, block)
        rig = undamped.matrix(pts[1], 0.0)[idx[:, None], idx[None, :]]
        pencil.prefill_block(pts[1], rig, act[1])
        return pencil

    return undamped, st, block, elastic_pencil, s_rig.imag


def _nutation(system) -> NutationMode:
    if system.rods:
        undamped, st, block, elastic_pencil, w0 = _nutation_start(system)
        fast = (_nutation_beyond_limit(system, undamped, st, block)
                or _nutation_below_limit(system, undamped, st, block, elastic_pencil, w0))
        if fast is not None:
            return fast
        if st.supercritical_rods:
            # the full solve decides (the continued root is never taken with a supercritical rod)
            return natural_frequencies(system).nutation
    finder = RootFinder(system)
    if not system.rods:
        return finder.solve().nutation
    st = finder.undamped_stability
    unstable = st.margin <= 0.0
    try:
        cont = finder.defining_nutation_root()
    except NumericalError:
        return natural_frequencies(system).nutation
    D = _plain(CharacteristicFunction(finder.undamped))
    ref, ok = _secant(D, cont, cont * (1 + 1e-6) + 1e-9j * finder.W, tol=1e-13)
    if ok and not st.supercritical_rods:
        u = np.array([complex(abs(ref.real), abs(ref.imag))])
        block = next(b for b in finder.blocks if 0 in b)
        s_d, ok_d = finder.continue_in_damping(u, [block])
        if ok_d.all():
            if finder.damped_any:
                grows = bool(s_d[0].real > 1e-10 * finder.W)
            else:
                grows = bool(finder.would_grow(u)[0]) if unstable else False
                grows |= bool(abs(u[0].imag) <= 1e-9 * abs(u[0]) and u[0].real > 0)
            # the rule of spinstab.nutation without the other roots: with every rod subcritical
            # exactly the hub mode of K's negative directions grows (or would grow), so a
            # continued root of the expected kind is the nutation; below the limit it stands
            # unless the rule could overrule it (hub share under 0.5 of the best candidate's)
            if grows == unstable and (unstable or finder._shares(u)[0] >= 0.5):
                x = complex(s_d[0].real, abs(s_d[0].imag))
                return NutationMode(frequency=float(x.imag), growth_rate=float(x.real),
                                    direction=nutation_direction(x, finder.damped))
    # a supercritical rod, a continued root of the other kind or a weak one: the full solve decides
    return natural_frequencies(system).nutation


def natural_frequencies(system, max_frequency: float | None = None) -> FrequencyResult:
    """Roots of det A(s) = 0 with Im s in [0, max_frequency] (rad/s), the nutation mode, the poles.

    Parameters
    ----------
    system : System
    max_frequency : float, optional
        Upper end of the band, rad/s; default max(3 W, 2 |rigid nutation|).

    Returns
    -------
    FrequencyResult
        ``roots`` ascending in frequency (s with Im >= 0; Re s is the growth
        rate, negative when damped), ``nutation`` (frequency, growth rate,
        direction), ``decoupled`` (the poles, per rod and plane) and
        ``certificate`` (completeness by the argument principle, certify.py;
        NumericalError if the list cannot be reconciled with the count).
    """
    if max_frequency is not None:
        max_frequency = _band(max_frequency, "natural_frequencies")
    # non-finite values (a trial point on a pole) are handled where they arise (the secant
    # skips them, the scans test them): no floating-point warnings reach the user
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return RootFinder(system, max_frequency).solve()

