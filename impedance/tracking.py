"""Roots along a parameter path: :func:`track_roots` and :func:`campbell`.

DERIVATION.md, "Root finding (solve.py, tracking.py)": along a parameter,
full solves, gaps. The roots of one full solve (:class:`RootFinder`,
certified) are continued from one value to the next by :class:`_Tracker`
(Newton starts from extrapolated slopes, the decoupled frequencies
followed, poles a root comes close to probed and factored out, the nutation
pair followed through the origin at a stability limit), with periodic full
solves merged in; roots that refuse a step are re-solved on certified
frequency windows around them (undamped systems), the others continued; a
value that fails is a gap and the sweep goes on.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from ..errors import ConfigError, NumericalError
from ..results import Root
from ..system import RADIAL
from .characteristic import CharacteristicFunction, _BlockDeterminants, nutation_direction
from .kernels import _lagrange, _origin_pair, _secant
from .model import ImpedanceModel
from .poles import _axial_decoupled, _damped_axial_pole
from .solve import RootFinder, _band
from .types import CampbellResult, NutationMode


#: a window solve covers the dropped roots' last and predicted frequencies and this much
#: (relative) on either side (the pole clusters of equal cable-like rods are 0.5% apart)
WINDOW_MARGIN = 0.03


class _Tracker:
    """Roots of det A followed along a parameter path by continuation (see :func:`campbell`).

    DERIVATION.md, "Root finding (solve.py, tracking.py)": along a parameter.

    Seeded by a full :class:`RootFinder` solve; at each new parameter value the
    roots (and the damped poles next to them, which are factored out of D)
    are extrapolated linearly from the last two values and refined together
    by secant iterations on their blocks' determinants. A step is refused
    (``step`` returns None) when a solve does not converge, a root moves by
    more than a quarter of its distance to the nearest other root of its
    block (or its mirror images -s, conj s) or pole, or a root comes within 2%
    of a pole that is not factored out: the caller then solves from scratch.
    """

    def __init__(self, finder: RootFinder, x: float, found: dict | None = None):
        found = finder.found if found is None else found
        self.blocks = finder.blocks
        self.wmax = finder.max_frequency
        self.which = np.array([self.blocks.index(b) for b in found["blocks"]], dtype=int)
        self.nutation = found["nutation"]
        self.pole = []  # per root: None or [rod index, plane, order k]
        # per root: the poles (indices into the pole array) within 2% that are not poles
        # of its block (they cannot disturb it), and the factored one
        self.ignore = []
        poles = self._decoupled_array(finder.decoupled)
        # (rod index, plane, count) of each entry of the pole array, to follow the poles
        self.layout = [(d["rod"], d["plane"], len(d["frequencies"])) for d in finder.decoupled]
        sp = np.full(found["s"].shape, np.nan + 0j)
        for j, (r, b) in enumerate(zip(found["undamped"], found["blocks"])):
            sp[j] = self._probe_poles(finder, r, b, poles)
        # per value: (x, roots, damped poles, decoupled frequencies, f' at the roots: NaN
        # where unknown)
        self.history = [(x, found["s"].copy(), sp, poles, np.full(sp.shape, np.nan + 0j))]

    def _probe_poles(self, finder, r, block, poles):
        """Probe the poles within 2% of the undamped root r (on the axis; else none) of ``block``.

        Appends to ``self.ignore`` the poles (indices into ``poles``) it need not keep
        clear of (order 0 in its block, or the one factored out) and to ``self.pole``
        the factored pole (rod index, plane, order) or None; returns that pole's
        (damped) value, NaN without one.
        """
        near = finder.poles_near(r, block) if r.real == 0 else []
        factored = next((q for q in near if q[3] >= 1), None)
        quiet = [wp for wp, _, _, k in near if k == 0] + ([factored[0]] if factored else [])
        self.ignore.append({int(q) for wp in quiet for q in np.nonzero(np.abs(poles - wp) <= 1e-9 * wp)[0]})
        if factored is None:
            self.pole.append(None)
            return np.nan + 0j
        wp, i, plane, k = factored
        self.pole.append((i, plane, k))
        return finder._damped_pole(wp, i, plane) if finder.damped_any else 1j * wp

    def adopt(self, old):
        """Take over the history of ``old`` (a tracker that reached this one's value).

        Each root that ``old`` holds at this value (same block, within 1e-7)
        keeps its earlier values, so that the next step is extrapolated
        (instead of a constant start after every full solve); other roots, and
        damped poles not factored by both, are held constant in the history.
        """
        x, s_new, sp_new, poles, _ = self.history[-1]
        x_old, s_old, sp_old, _, _ = old.history[-1]
        if x_old != x or len(old.history) < 2:
            return
        match = np.full(s_new.size, -1)
        for j, (z, b) in enumerate(zip(s_new, self.which)):
            d = np.abs(s_old - z)
            d[old.which != b] = np.inf
            k = int(np.argmin(d)) if d.size else -1
            if k >= 0 and d[k] <= 1e-7 * abs(z):
                match[j] = k
        has = match >= 0
        # the same damped pole factored by both (equal rods share poles: compared by value)
        same_pole = np.array([m >= 0 and self.pole[j] is not None and old.pole[m] is not None
                              and abs(sp_old[m] - sp_new[j]) <= 1e-9 * abs(sp_new[j])
                              for j, m in enumerate(match)], dtype=bool)
        history = []
        for xh, sh, sph, ph, slh in old.history:
            s_h, sp_h, sl_h = s_new.copy(), sp_new.copy(), np.full(s_new.shape, np.nan + 0j)
            s_h[has], sl_h[has] = sh[match[has]], slh[match[has]]
            sp_h[same_pole] = sph[match[same_pole]]
            history.append((xh, s_h, sp_h, ph if ph.shape == poles.shape else poles, sl_h))
        # at x itself: this tracker's roots, with old's slopes
        self.history = history[:-1] + [self.history[-1][:4] + (history[-1][4],)]

    @staticmethod
    def _decoupled_array(decoupled):
        return np.array([f for d in decoupled for f in d["frequencies"]], dtype=float)

    def _poles(self, model, estimate):
        """The decoupled frequencies (rad/s) of ``model``, laid out as the pole array.

        Radial rods' from the extrapolated ``estimate`` (Halley refinement,
        :meth:`RadialRodSolver.decoupled_near`; equal rods share the work),
        axial rods' in closed form.
        """
        W = model.W
        out = np.empty(estimate.shape)
        done = {}
        pos = 0
        for rod_i, plane, m in self.layout:
            kind, fr, solver, _, _ = model.rods[rod_i]
            if kind == RADIAL:
                # the meridian frequencies once per solver; omega_eq^2 = omega_mer^2 - W^2
                key = (id(solver), m)
                if key not in done:
                    est = estimate[pos:pos + m] / W
                    done[key] = solver.decoupled_near(est if plane == "meridian" else np.sqrt(est ** 2 + 1.0),
                                                      "meridian")
                mer = done[key]
                out[pos:pos + m] = W * (mer if plane == "meridian" else np.sqrt(mer ** 2 - 1.0))
            else:
                out[pos:pos + m] = _axial_decoupled(fr, W, m // 2)
            pos += m
        return out

    def _weights(self, x):
        """Lagrange weights extrapolating the history (up to 3 values: quadratic) to x."""
        return _lagrange([h[0] for h in self.history], x)

    def _slope_estimate(self, x):
        """f' at the roots extrapolated to x from the values where it is known (NaN: none).

        Per root the latest known values are used, up to three (quadratic in x).
        """
        xs = [h[0] for h in self.history]
        sl = np.array([h[4] for h in self.history])  # (values, roots)
        known = np.isfinite(sl)
        out = np.full(sl.shape[1], np.nan + 0j)
        # roots grouped by the values where their slope is known (a root that converged
        # in one Newton step has none measured there: its earlier ones are used)
        patterns = {}
        for r in range(sl.shape[1]):
            patterns.setdefault(tuple(np.nonzero(known[:, r])[0]), []).append(r)
        for rows, cols in patterns.items():
            if rows:
                w = _lagrange([xs[i] for i in rows], x)
                out[cols] = sum(wi * sl[i, cols] for wi, i in zip(w, rows))
        return out

    def _extrapolate(self, x, k):
        return sum(w * h[k] for w, h in zip(self._weights(x), self.history))

    def step(self, system, x, lenient: bool = False, partial: bool = False):
        """:meth:`_step`; numerical trouble at a trial point refuses the step (None)."""
        self.dropped = []
        try:
            return self._step(system, x, lenient, partial)
        except NumericalError:
            return None

    def copy(self):
        """An independent copy (a trial step on it leaves this tracker as it was)."""
        new = object.__new__(_Tracker)
        new.__dict__.update(self.__dict__)
        new.which = self.which.copy()
        new.pole = list(self.pole)
        new.ignore = [set(q) for q in self.ignore]
        new.history = [(xh, s.copy(), sp.copy(), p, sl.copy()) for xh, s, sp, p, sl in self.history]
        return new

    def _step(self, system, x, lenient: bool = False, partial: bool = False):
        """Roots at parameter value x (system = the system there): (s, nutation index).

        None when the step is refused (a smaller step may succeed), "restart"
        when only a full solve can go on (a root came next to a pole).
        ``partial``: as ``lenient``, but the step is refused (None) when the
        nutation fails; the failed roots in the band are listed in
        ``self.dropped`` as (block index, last s, predicted s), for a window
        solve (:func:`_track`).
        ``lenient``: a root whose step fails is dropped instead (for roots
        continued backwards only to add them to earlier values); None when
        every root fails.
        """
        W = system.spin_rate
        model = ImpedanceModel(system)
        pred = np.array(self._extrapolate(x, 1), dtype=complex)  # a copy: history stays intact
        sp = self._extrapolate(x, 2).copy()
        poles = self._poles(model, self._extrapolate(x, 3))
        if len(self.history) == 1:
            self._follow_poles(pred, poles)
        kk = np.zeros(pred.shape)
        # the damped poles factored out, refined from their extrapolation: radial ones per
        # solver in one vectorised solve (roots next to the same pole share it: equal rods
        # share a solver), axial ones in closed form
        requests = {}
        for j, info in enumerate(self.pole):
            if info is not None and model.rods[info[0]].kind == RADIAL:
                solver = model.rods[info[0]].solver
                keys = requests.setdefault(id(solver), (solver, {}))[1]
                keys.setdefault((info[1], np.round(sp[j], 9)), []).append(j)
        for solver, keys in requests.values():
            p, ok = solver.refine_poles([key[1] / W for key in keys], [key[0] for key in keys])
            if not ok.all():
                return None
            for pj, js in zip(p, keys.values()):
                sp[js] = pj * W
        for j, info in enumerate(self.pole):
            if info is None:
                continue
            i, plane, k = info
            kind, fr, _, _, _ = model.rods[i]
            if kind != RADIAL:
                sp[j] = _damped_axial_pole(fr, W, fr.rod.damping * model.damping_scale, sp[j])
            kk[j] = k
            # a root next to a pole moves with it: predicted at its (extrapolated) offset
            offset = sum(w * (h[1][j] - h[2][j]) for w, h in zip(self._weights(x), self.history))
            pred[j] = sp[j] + offset
        dets = _BlockDeterminants(model, self.blocks)
        has_pole = kk > 0
        j = self.nutation
        # (only where extrapolation is suspect: the root moves by over 10% of its modulus)
        if j >= 0 and not has_pole[j] and abs(pred[j] - self.history[-1][1][j]) > 0.1 * abs(self.history[-1][1][j]):
            near = self._origin_pair(dets, j, pred, poles, W)
            if near is not None:
                pred[j] = near

        def f(z, idx):
            v = dets(z, self.which[idx])
            h = has_pole[idx]
            if h.any():
                v[h] = v[h] * ((z[h] - sp[idx][h]) / W) ** kk[idx][h]
            return v

        # from an extrapolated start the secant converges in 3-5 evaluations; one that has
        # not in 15 is passing a double root or a pole (the step is refused and halved)
        # the first step is Newton's with the slope of the last value's final secant (one
        # evaluation of A fewer than a fresh pair of points)
        slopes = np.full(pred.shape, np.nan + 0j)
        slope = self._slope_estimate(x)
        known = np.isfinite(slope)
        # trial points stay within twice the band (and twice the roots' own moduli)
        bound = 2.0 * max(self.wmax, float(np.abs(pred).max(initial=0.0)), W)
        s, ok = _secant(f, pred, np.where(known, pred, pred * (1 + 1e-6) + 1e-9 * W), tol=1e-12,
                        maxit=15, slope=slope, slopes=slopes, bound=bound)
        soft = lenient or partial
        if not ok.all() and not soft:
            return None
        bad = ~ok
        # separation: other roots of the block and their mirror images, poles (+/-); a
        # double root's partner (within 1e-8) moves with it and does not count. Poles of the
        # root's block only (those not in it, and the factored one, are left out). Roots of
        # other blocks cross freely: each root is solved on its own block; the root's own
        # mirror images (-s, conj s: the same mode) and the origin (the structural zeros
        # there are divided out) do not count, so that a root can pass through zero at a
        # stability limit. (All pairs at once; then the roots in index order.)
        n = pred.size
        live = np.ones((n, poles.size), dtype=bool)
        for j, ig in enumerate(self.ignore):
            live[j, [q for q in ig if q < poles.size]] = False
        a, b = pred[:, None], pred[None, :]
        d_roots = np.minimum.reduce([np.abs(b - a), np.abs(b.conj() - a), np.abs(-b - a), np.abs(-b.conj() - a)])
        d_roots[~((self.which[:, None] == self.which[None, :]) & ~np.eye(n, dtype=bool))] = np.inf
        d_poles = np.minimum(np.abs(1j * poles[None, :] - a), np.abs(-1j * poles[None, :] - a))
        d_poles[~live] = np.inf
        d = np.concatenate([d_roots, d_poles], axis=1)
        d[d <= 1e-8 * np.abs(pred)[:, None]] = np.inf
        sep = np.minimum(d.min(axis=1, initial=np.inf), np.abs(pred))
        moved = np.abs(s - pred) > 0.25 * sep
        if moved.any():
            moved &= ~self._moved_alike(s, pred, poles, d, sep)
        # two roots of a block that converged to one (or its mirror image) while they were
        # apart at the last value: one of them jumped (the pair next to a pole): refused
        old_s = self.history[-1][1]
        if old_s.shape == s.shape and n > 1:
            a2, b2 = s[:, None], s[None, :]
            dn = np.minimum.reduce([np.abs(b2 - a2), np.abs(b2.conj() - a2), np.abs(-b2 - a2),
                                    np.abs(-b2.conj() - a2)])
            ao, bo = old_s[:, None], old_s[None, :]
            do = np.minimum.reduce([np.abs(bo - ao), np.abs(bo.conj() - ao), np.abs(-bo - ao),
                                    np.abs(-bo.conj() - ao)])
            same_block = (self.which[:, None] == self.which[None, :]) & ~np.eye(n, dtype=bool)
            scale = np.maximum(np.abs(s)[:, None], 1e-300)
            merged = same_block & (dn <= 1e-7 * scale) & (do > 1e-5 * scale)
            moved |= merged.any(axis=1)
        # within 2% of a pole: its order is probed (and it is factored out). A root that has a
        # pole factored out already and hugs it (SciSpin-1: 1e-4 from its equatorial pole,
        # 1.4% from the meridian pole of four equal rods) is not disturbed by a second pole at
        # over 10x that distance (the separation test guards it): within 2% and 10x only
        rel = np.where(has_pole, np.minimum(0.02, 10 * np.abs(s - sp) / np.maximum(np.abs(s), 1e-300)), 0.02)
        close = live & (np.abs(np.abs(s)[:, None] - poles[None, :]) < rel[:, None] * np.abs(s)[:, None])
        for j in np.nonzero((moved | close.any(axis=1)) & ~bad)[0]:
            if moved[j]:
                if not soft:
                    return None
                bad[j] = True
                continue
            if not self._close_poles(model, j, np.nonzero(close[j])[0], poles, abs(s[j].imag), sp):
                if not soft:
                    return "restart"  # a root came next to a pole: its order must be found afresh
                bad[j] = True
        keep = (np.abs(s.imag) <= 1.5 * self.wmax) & ~bad
        # (a partial step lets the nutation fail too: a window solve re-identifies it)
        nut_failed = partial and self.nutation >= 0 and bad[self.nutation]
        if (self.nutation >= 0 and not keep[self.nutation] and not lenient and not nut_failed) or not keep.any():
            return None
        if partial:
            # the failed roots in the band or entering it (a failed root above it, last and
            # predicted, is let go: a full solve would not list it either)
            last = self.history[-1][1]
            band = np.minimum(np.abs(last.imag), np.abs(pred.imag)) <= self.wmax
            self.dropped = [(int(self.which[j]), complex(last[j]), complex(pred[j]), j == self.nutation)
                            for j in np.nonzero(bad & (band | (np.arange(n) == self.nutation)))[0]]
        self.history = self.history[-2:] + [(x, s, sp, poles, slopes)]
        self.model = model  # the damped model at x (reused by the caller)
        if not keep.all():
            self._drop(~keep)
        return self.history[-1][1], self.nutation

    def _follow_poles(self, pred, poles):
        """First step after a full solve (no history to extrapolate): a root within 10% of a pole
        is predicted to scale with that pole (in place).

        The constant prediction leaves such a root on the wrong side of a pole that moved
        (cable-like rods: every frequency ~ W), and the secant from there is repelled to
        another root (SciSpin-1 below 0.6 rad/s: every first step was refused).
        """
        old = self.history[-1][3]
        if np.shape(old) != np.shape(poles) or not poles.size:
            return
        for j in range(pred.size):
            if self.pole[j] is not None:
                continue  # a factored pole: predicted at its offset below
            w = abs(pred[j].imag)
            q = int(np.argmin(np.abs(old - w)))
            if w > 0 and old[q] > 0 and abs(old[q] - w) < 0.1 * w:
                pred[j] = complex(pred[j].real, pred[j].imag * poles[q] / old[q])

    def _moved_alike(self, s, pred, poles, d, sep):
        """Roots whose difference to their nearest neighbour changed by < a quarter of their separation.

        A root next to a pole (or another root of its block) that moves along with
        it (cable-like rods: every frequency scales with W) drifts by more than a
        quarter of its separation per step from a poor prediction (the first step
        after a full solve is predicted constant) without any risk: a jump to the
        neighbour, or across it, changes the difference by about the separation.
        So such a move is accepted when the difference to the binding neighbour
        (same mirror image) changed by less than a quarter of the separation
        since the last value. (DERIVATION.md, "Root finding": along a parameter.)
        """
        n = s.size
        out = np.zeros(n, dtype=bool)
        old_s, old_poles = self.history[-1][1], self.history[-1][3]
        if old_s.shape != s.shape or np.shape(old_poles) != np.shape(poles):
            return out
        k = np.argmin(d, axis=1)
        for j in range(n):
            if not np.isfinite(sep[j]) or sep[j] >= abs(pred[j]):
                continue
            kj = int(k[j])
            if kj < n:
                # the mirror image of root kj nearest root j at the prediction
                forms = (lambda z: z, np.conj, lambda z: -z, lambda z: -np.conj(z))
                fm = min(forms, key=lambda f: abs(f(pred[kj]) - pred[j]))
                new_d, old_d = s[j] - fm(s[kj]), old_s[j] - fm(old_s[kj])
            else:
                q = kj - n
                sgn = 1.0 if abs(1j * poles[q] - pred[j]) <= abs(-1j * poles[q] - pred[j]) else -1.0
                new_d, old_d = s[j] - sgn * 1j * poles[q], old_s[j] - sgn * 1j * old_poles[q]
            out[j] = abs(new_d - old_d) <= 0.25 * sep[j]
        return out

    def _origin_pair(self, dets, j, pred, poles, W, m=16):
        """Root j predicted from the zeros of D next to the origin (None where that does not apply).

        Near a stability limit the nutation pair (s, conj s) closes on the
        origin, meets on the real axis and leaves as a real pair, one root
        passing through zero at the limit: a square-root branch point in the
        parameter that extrapolation cannot follow. Within a disk around the
        origin that holds the pair and nothing else of the block (radius
        rho: 3x the root's last and predicted moduli, at most half the
        distance to the block's other roots, the poles and +/- jW), D is
        analytic: its Taylor coefficients follow from ``m`` values on the
        circle (an FFT; aliasing ~ (rho / R)^m), the polynomial's two zeros in
        the disk are the pair. The root with Im > 0 is predicted, or of a real
        pair the one with the larger real part (as the full solve reports it).
        """
        last = self.history[-1][1][j]
        mine = self.history[-1][1][(self.which == self.which[j]) & (np.arange(pred.size) != j)]
        R = np.min(np.concatenate([np.abs(mine), poles, [W]]))
        rho = 3.0 * max(abs(last), abs(pred[j]))
        if not rho <= 0.5 * R:
            return None
        return _origin_pair(lambda z: dets(z, np.full(z.size, self.which[j])), rho, m)

    def _close_poles(self, model, j, idx, poles, w, sp_step):
        """Handle the poles ``idx`` that root j (at frequency w) came within 2% of; False: restart.

        The order of each in the block's undamped determinant is probed
        (:meth:`RootFinder._pole_orders`; a block sees only some rod planes:
        the Omega3~ block, e.g., no meridian modes). Quiet poles (order 0), and
        the equal poles of equal rods, are ignored by root j from then on (the
        order is structural). One pole of order k >= 1 is factored out of the
        root's function from the next step on, as a full solve would (its
        damped value computed here, its earlier values in the history shifted
        as the undamped pole moved); more than one: the root is solved afresh.
        """
        system = model.system
        D0 = CharacteristicFunction(ImpedanceModel(system, damping_scale=0.0), block=self.blocks[self.which[j]])
        wps = poles[idx]
        orders = RootFinder._pole_orders(D0, wps, np.where(w > wps, -1.0, 1.0))
        active = {round(float(wp), 9) for wp, k in zip(wps, orders) if k != 0}
        if len(active) > 1 or self.pole[j] is not None:
            return False
        self.ignore[j] |= {int(q) for wp in wps for q in np.nonzero(np.abs(poles - wp) <= 1e-9 * wp)[0]}
        if not active:
            return True
        q, k = next((int(q), k) for q, k in zip(idx, orders) if k != 0)
        rod_i, plane = self._pole_owner(q)
        kind, fr, solver, _, _ = model.rods[rod_i]
        W = model.W
        if kind == RADIAL:
            sp = W * solver.damped_pole(poles[q] / W, plane)
        else:
            sp = _damped_axial_pole(fr, W, fr.rod.damping * model.damping_scale, 1j * poles[q])
        self.pole[j] = (rod_i, plane, k)
        for h in self.history:
            h[2][j] = sp + 1j * (h[3][q] - poles[q])
        sp_step[j] = sp  # this step's entry of the history
        return True

    def window_finder(self, system, max_frequency):
        """A :class:`RootFinder` of ``system`` (undamped) built from this tracker's state at its last value.

        Its model (the step's), blocks and decoupled frequencies (the pole array
        followed to this value, in the layout of the full solve that seeded the
        tracker) instead of computing them afresh: what a window solve needs
        (scan, pole orders, certificate). ``covers(w)``: every pole below w is listed.
        """
        finder = RootFinder.__new__(RootFinder)
        poles = self.history[-1][3]
        finder.system, finder.W = system, system.spin_rate
        finder.undamped = finder.damped = self.model
        finder.damped_any = False
        finder.blocks = self.blocks
        finder.root_blocks = []
        finder.max_frequency = float(max_frequency)
        dec, pos = [], 0
        for rod_i, plane, m in self.layout:
            dec.append({"rod": rod_i, "plane": plane, "frequencies": [float(x) for x in poles[pos:pos + m]]})
            pos += m
        finder.decoupled = dec
        finder.poles = sorted(float(x) for x in poles)
        finder._pole_array = np.array(finder.poles, dtype=float)
        finder._damped_pole_cache, finder._poles_near_cache = {}, {}
        top = min((max(d["frequencies"]) for d in dec if d["frequencies"]), default=np.inf)
        finder.covers = lambda w: w <= top
        return finder

    def add_roots(self, finder, b, roots, past=None):
        """Append undamped roots of block index b found at this tracker's last value (a window solve).

        Their poles within 2% are probed as at a full solve (:meth:`__init__`);
        their history is constant (no slope: the next step starts from them), or
        ``past[k]`` (values of root k at the earlier entries of the history).
        """
        poles = self.history[-1][3]
        past = past or [None] * len(roots)
        for r, pk in zip(roots, past):
            r = complex(r)
            sp = self._probe_poles(finder, 1j * abs(r.imag), self.blocks[b], poles)  # (finder undamped)
            self.which = np.append(self.which, b)
            n = len(self.history)
            vals = list(pk)[-(n - 1):] if pk is not None and n > 1 and len(pk) >= n - 1 else [r] * (n - 1)
            vals = vals + [r]
            self.history = [(xh, np.append(sh, v), np.append(sph, sp), ph, np.append(slh, np.nan + 0j))
                            for (xh, sh, sph, ph, slh), v in zip(self.history, vals)]

    def _pole_owner(self, q):
        """(rod index, plane) of entry q of the pole array."""
        pos = 0
        for rod_i, plane, m in self.layout:
            if q < pos + m:
                return rod_i, plane
            pos += m
        raise IndexError(q)

    def _drop(self, gone):
        keep = np.nonzero(~gone)[0]
        if self.nutation >= 0:
            self.nutation = -1 if gone[self.nutation] else int(np.searchsorted(keep, self.nutation))
        self.which = self.which[keep]
        self.pole = [self.pole[j] for j in keep]
        self.ignore = [self.ignore[j] for j in keep]
        self.history = [(x, s[keep], sp[keep], poles, sl[keep]) for x, s, sp, poles, sl in self.history]


def _roots_of(s, nutation, wmax):
    """Sorted Root list (Im >= 0, |Im| <= wmax) and the nutation Root from internal roots s."""
    roots = [Root(complex(x.real, abs(x.imag)), "nutation" if i == nutation else "rod")
             for i, x in enumerate(s) if abs(x.imag) <= wmax * (1 + 1e-12) or i == nutation]
    roots.sort(key=lambda r: (r.s.imag, r.s.real))
    return roots


def track_roots(system, path: str, values, max_frequency: float | None = None, check_every: int = 20):
    """Roots of det A along a parameter path, by continuation checked against full solves.

    DERIVATION.md, "Root finding (solve.py, tracking.py)": along a parameter, full solves, gaps.

    The first value, every ``check_every``-th and the last are solved from
    scratch (:class:`RootFinder`); in between the roots are continued from
    the previous values (:class:`_Tracker`). Roots that fail a step are
    re-solved on frequency windows around them (the block's scan restricted
    to the window, its zeros counted by the argument principle; undamped
    systems), the others kept as continued; where that cannot be done the
    step is retried in halves, then that value is solved from scratch and
    the continuation restarts from it. At a full solve the continued roots are merged with
    the fresh ones (a continued root is a converged zero of det A, and the
    scan can miss one of a tight pair next to a pole that the continuation
    kept); fresh roots the continuation did not have (they entered the band,
    or an earlier scan missed them) are continued backwards to the previous
    full solve, and where that fails those values are solved from scratch.
    After a restart, the roots of every block that gained roots are continued
    backwards while that adds roots to the earlier values. The nutation mode
    is the one identified by the full solves (continued from the rigid body)
    and continued in between (through the origin at a stability limit:
    :meth:`_Tracker._origin_pair`).
    Details and the tests behind each rule: DERIVATION.md, "Root finding".

    Parameters
    ----------
    system : System
    path : str
        Parameter path (``spin_rate``, ``rods[*].bending_stiffness``, ...).
    values : array_like, shape (n,)
        Parameter values, SI units, in sweep order.
    max_frequency : float, optional
        Band, rad/s; default: that of the system at the last value.
    check_every : int
        Spacing of the full solves.

    Returns
    -------
    list of (roots, nutation Root, System), int
        Per value: the sorted roots (Im >= 0, ascending), the nutation root and
        the system (None at a value that could be solved neither by continuation
        nor from scratch: a gap; :func:`campbell` reports the reasons); and the
        number of values solved from scratch.

    Raises
    ------
    ConfigError
        Empty, non-finite or non-monotonic values, an unknown path, a band
        max_frequency that is not finite and positive, check_every < 1.
    NumericalError
        No value could be solved.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        rows, solved, _, _, _, _ = _track(system, path, values, max_frequency, check_every)
    return rows, solved


def _track(system, path, values, max_frequency, check_every):
    """:func:`track_roots`, and per value the damped ImpedanceModel built there (for reuse)."""
    from ..paths import set_parameter

    values = _sweep_values(values, "track_roots", path)
    check_every = _check_every(check_every, "track_roots")
    try:
        systems = [set_parameter(system, path, float(v)) for v in values]
    except ConfigError:
        raise
    except (KeyError, ValueError, TypeError, IndexError, AttributeError) as err:
        raise ConfigError("path", f"track_roots: cannot set {path!r}: {err}") from None
    if max_frequency is None:
        max_frequency = RootFinder(systems[-1]).max_frequency
    max_frequency = _band(max_frequency, "track_roots")
    out = [None] * len(values)     # per value: (internal roots s, blocks, nutation index)
    models = [None] * len(values)  # per value: the damped model of its system
    solved = set()                 # values solved from scratch
    certificates = {}              # per value solved from scratch: its certificate (certify.py)

    gaps = {}                      # value index -> why it could not be solved
    windows = {}                   # value index -> its window solves [(lo, hi, certificate)]

    def full(i):
        """A full solve at value i (certified); None (and a gap with its reason) where it fails."""
        try:
            finder = RootFinder(systems[i], max_frequency)
            finder.solve()  # certified: raises NumericalError if the root list is not complete
        except NumericalError as err:
            from .certify import POLE_REACH

            W = systems[i].spin_rate
            # the band is the sweep's (that of its largest value): at a slow spin it asks for
            # many times W of the rods, which is what the rod solver could not resolve
            gaps.setdefault(i, f"{err} [band asked for at this value: Im s up to {max_frequency:.4g} rad/s"
                               + (f" = {max_frequency / W:.3g} W (W = {W:.4g} rad/s); the certificate needs the "
                                  f"rods' modes up to {POLE_REACH:g}x the band; a narrower band (--max-frequency) may "
                                  "resolve it]"
                                  if W > 0 else "]"))
            return None
        gaps.pop(i, None)
        solved.add(i)
        cert = getattr(finder, "certificate", None)  # (none for a craft without rods)
        certificates[i] = cert.to_dict() if cert is not None else None
        models[i] = finder.damped
        return finder

    def advance(tracker, x_from, i, x_to, depth=0):
        # a refused step is retried in halves (intermediate values not reported), 3 levels
        sy = systems[i] if x_to == values[i] else set_parameter(system, path, float(x_to))
        res = tracker.step(sy, x_to)
        if res is not None and not isinstance(res, str) and x_to == values[i]:
            models[i] = tracker.model
        if res is not None or depth >= 3:
            return None if isinstance(res, str) else res
        x_mid = 0.5 * (x_from + x_to)
        if advance(tracker, x_from, i, x_mid, depth + 1) is None:
            return None
        return advance(tracker, x_mid, i, x_to, depth + 1)

    def state(tracker, res):
        s, nut = res
        return {"s": s.copy(), "undamped": 1j * np.abs(s.imag), "nutation": nut,
                "blocks": [tracker.blocks[w] for w in tracker.which]}

    def union(base, extra):
        """base's roots plus extra's roots that base lacks (same block, 1e-7); the new ones' indices."""
        merged = {k: (list(v) if k != "nutation" else v) for k, v in base.items()}
        new = []
        for j, (x, b) in enumerate(zip(extra["s"], extra["blocks"])):
            x_up = complex(x.real, abs(x.imag))
            if not any(bb == b and abs(complex(y.real, abs(y.imag)) - x_up) <= 1e-7 * abs(x_up)
                       for y, bb in zip(merged["s"], merged["blocks"])):
                for key in ("s", "undamped", "blocks"):
                    merged[key].append(extra[key][j])
                new.append(j)
        merged["s"], merged["undamped"] = np.array(merged["s"]), np.array(merged["undamped"])
        return merged, new

    def nutation_of(o):
        return complex(o["s"][o["nutation"]].real, abs(o["s"][o["nutation"]].imag)) if o["nutation"] >= 0 else None

    def same_root(a, b):
        a = complex(a.real, abs(a.imag))
        return b is not None and abs(a - b) <= 1e-7 * max(abs(b), 1e-300)

    def rescan(lo, hi):
        """Values lo..hi-1 solved from scratch (merged with the continued roots; their nutation)."""
        for k in range(lo, hi):
            if k not in solved and out[k] is not None:
                fk = full(k)
                if fk is not None:
                    out[k], _ = union(dict(fk.found), out[k])
                else:
                    gaps.pop(k, None)  # the continued roots stand

    def subset(found, idx):
        return {"s": found["s"][idx], "undamped": np.asarray(found["undamped"])[idx], "nutation": -1,
                "blocks": [found["blocks"][j] for j in idx]}

    def window(i, tracker):
        """Re-solve the roots ``tracker`` dropped in its partial step to value i (in place).

        Each block's dropped roots are re-solved on a frequency window around their
        last and predicted frequencies (:meth:`RootFinder.window_roots`, the
        block's continued roots there reused), counted by the argument principle
        (:func:`~.certify.certify_window`) and added to the tracker; the other
        roots stay as continued. False (the tracker is then unusable) where a
        full solve is needed instead: a damped system, a window that needs poles
        the tracker does not list, a root count that is not conserved (a root
        that left the window unseen, a pair that appeared), a certificate that
        fails (DERIVATION.md, "Root finding": window solves).
        """
        from .certify import certify_window
        sy = systems[i]
        lost = [d[0] for d in tracker.dropped if d[3]]  # the block of the failed nutation
        if any(r.damping > 0 for r in sy.rods) or (tracker.nutation < 0 and not lost):
            return False
        finder = tracker.window_finder(sy, max_frequency)
        s = tracker.history[-1][1]
        # per block, the dropped roots' intervals (last and predicted frequency, widened by
        # WINDOW_MARGIN; the tracker holds roots up to 1.5 W_max: a root leaving the band at
        # the top is found above it, as it would have been continued), overlapping ones merged
        spans = []
        for b in sorted({d[0] for d in tracker.dropped}):
            iv = sorted(((1 - WINDOW_MARGIN) * min(abs(d[1].imag), abs(d[2].imag)),
                         min((1 + WINDOW_MARGIN) * max(abs(d[1].imag), abs(d[2].imag)), 1.5 * max_frequency),
                         d[3]) for d in tracker.dropped if d[0] == b)
            merged = [list(iv[0])]
            for lo, hi, nut in iv[1:]:
                if lo <= merged[-1][1]:
                    merged[-1][1] = max(merged[-1][1], hi)
                    merged[-1][2] = merged[-1][2] or nut
                else:
                    merged.append([lo, hi, nut])
            spans += [(b, lo, hi, nut, sum(1 for q in iv if lo <= q[0] and q[1] <= hi)) for lo, hi, nut in merged]
        if not spans:
            return True  # only roots above the band failed: let go
        done = []
        for b, lo, hi, has_nut, n_dropped in spans:
            if not lo < hi or lo <= 1e-3 * finder.W or not finder.covers(hi):
                return False
            mine = np.nonzero((tracker.which == b) & (np.abs(s.imag) > lo) & (np.abs(s.imag) < hi))[0]
            try:
                roots, grid = finder.window_roots(b, lo, hi, known=s[mine])
            except NumericalError:
                return False
            if roots is None or grid.size < 2:
                return False
            lo, hi = float(grid[0]), float(grid[-1])
            inside = [z for z in roots if lo <= abs(z.imag) <= hi]
            # as many roots as the block's continued roots in the window plus its dropped ones
            # (a root that left the window unseen, or a pair that appeared: a full solve);
            # above the band the tracker holds only the roots it continued there: more may be
            # found, which it then holds too
            expected = int(np.sum((np.abs(s[mine].imag) >= lo) & (np.abs(s[mine].imag) <= hi)))
            expected += n_dropped
            above = sum(1 for z in inside if abs(z.imag) > max_frequency)
            if not expected <= len(inside) <= expected + above or len(inside) != len(roots):
                return False
            cert = certify_window(finder, b, lo, hi, roots)
            if not cert.certified:
                return False
            if has_nut and len(roots) - len(mine) != 1:
                return False  # the nutation is the window's one new root, or not identified here
            done.append((lo, hi, cert, b, roots[len(mine):], has_nut))
        for lo, hi, cert, b, new, has_nut in done:
            if has_nut:
                # every other root of the nutation's block in the window is a continued one and
                # the count is conserved: the one new root is the nutation continued
                tracker.nutation = tracker.which.size
            tracker.add_roots(finder, b, new)
        tracker.dropped = []
        windows[i] = [(lo, hi, cert) for lo, hi, cert, _, _, _ in done]
        return True

    def proceed(tracker, i, last):
        """Continue ``tracker`` to value i: (tracker there, roots at i as a state dict, or None).

        A partial step (on a copy): the roots that fail it are re-solved on windows
        around them (:func:`window`); where that cannot be done, the step is halved
        (:func:`advance`); None where that fails too (the caller solves from scratch).
        """
        if any(r.damping > 0 for r in systems[i].rods):
            # (windows scan the undamped determinant on the frequency axis: a damped system
            # is continued, halved and solved from scratch as before)
            res = advance(tracker, values[i - 1], i, values[i])
            return tracker, (state(tracker, res) if res is not None else None)
        trial = tracker.copy()
        res = trial.step(systems[i], values[i], partial=True)
        if res is not None and not trial.dropped:
            models[i] = trial.model
            return trial, state(trial, res)
        if res is not None and window(i, trial):
            models[i] = trial.model
            return trial, state(trial, (trial.history[-1][1], trial.nutation))
        res = advance(tracker, values[i - 1], i, values[i])
        return tracker, (state(tracker, res) if res is not None else None)

    def grown_backwards(finder, i, last, grown):
        """Roots ``grown`` of the full solve at i continued back to the value after ``last``
        while that adds roots the earlier values lack (leniently: a root that cannot be
        continued, such as the nutation pair meeting on the real axis at a stability limit,
        is dropped from this search)."""
        back = _Tracker(finder, values[i], found=subset(out[i], grown))
        for j in range(i - 1, last, -1):
            r = back.step(systems[j], values[j], lenient=True)
            if r is None:
                return
            out[j], added = union(out[j], state(back, r))
            if not added:
                return

    def new_backwards(finder, i, last, fresh, new):
        """Roots ``new`` of the checkpoint at i continued back to the previous full solve
        ``last``; where a step fails, the rest of that stretch is solved from scratch."""
        back = _Tracker(finder, values[i], found=subset(fresh, new))
        for j in range(i - 1, last, -1):
            r = advance(back, values[j + 1], j, values[j]) if j not in solved else None
            if r is None:
                rescan(last + 1, j + 1)
                return
            out[j], _ = union(out[j], state(back, r))

    tracker, last = None, -1
    for i in range(len(values)):
        if tracker is None:
            # the start, or after a gap: from scratch
            finder = full(i)
            if finder is not None:
                out[i] = dict(finder.found)
                tracker, last = _Tracker(finder, values[i]), i
            continue
        if not (i % check_every == 0 or i == len(values) - 1):
            tracker, st = proceed(tracker, i, last)
            if st is not None:
                out[i] = st
                continue
            finder = full(i)
            if finder is None:
                tracker = None  # a gap: the sweep goes on from scratch at the next value
                continue
            out[i] = dict(finder.found)
            # the nutation identified afresh, continued one value back: another root than the
            # continued nutation there means the identity changed branch in between (a veering
            # with a rod mode): that stretch is identified by full solves
            if i - 1 > last and out[i]["nutation"] >= 0:
                probe = _Tracker(finder, values[i], found=subset(out[i], [out[i]["nutation"]]))
                r = probe.step(systems[i - 1], values[i - 1])
                if r is not None and not same_root(r[0][0], nutation_of(out[i - 1])):
                    rescan(last + 1, i)
            # a block with more roots than the continuation held: roots appeared (next to a
            # pole, where the earlier scan missed them, or from above the band); its roots are
            # continued backwards while that adds roots the earlier values lack
            held = Counter(tracker.blocks[w] for w in tracker.which)
            grown = [j for j, b in enumerate(out[i]["blocks"]) if Counter(out[i]["blocks"])[b] > held[b]]
            if grown:
                grown_backwards(finder, i, last, grown)
            tracker, last = _Tracker(finder, values[i]), i
            continue
        tracker, st = proceed(tracker, i, last)
        # a full solve: the union of the fresh roots and the continued ones (the scan can
        # miss a root of a tight cluster next to a pole that the continuation kept)
        finder = full(i)
        if finder is None:
            if st is None:
                tracker = None
            else:
                # the checkpoint failed, the continued roots stand (not checked here)
                gaps.pop(i, None)
                out[i] = st
            continue
        fresh = dict(finder.found)
        merged, _ = union(fresh, st) if st is not None else (fresh, [])
        out[i] = merged
        # the continued nutation is not the one identified afresh (the identity changed
        # branch in between, at a veering with a rod mode): that stretch by full solves
        if st is not None and st["nutation"] >= 0 and not same_root(st["s"][st["nutation"]], nutation_of(fresh)):
            rescan(last + 1, i)
        # fresh roots the continuation did not have (they entered the band, or the earlier
        # scan missed them): continued backwards to the previous full solve
        _, new = union(st, fresh) if st is not None else (None, list(range(len(fresh["s"]))))
        if new:
            new_backwards(finder, i, last, fresh, new)
        continued = tracker if st is not None else None
        tracker, last = _Tracker(finder, values[i], found=merged), i
        if continued is not None:
            tracker.adopt(continued)
    if len(gaps) == len(values):
        raise NumericalError(f"no value of {path} could be solved; at {values[0]:g}: {gaps[0]}")
    rows = []
    for o, sy in zip(out, systems):
        if o is None:
            rows.append(None)
            continue
        roots = _roots_of(o["s"], o["nutation"], max_frequency)
        rows.append((roots, next(r for r in roots if r.kind == "nutation"), sy))
    gap_list = [{"value": float(values[i]), "reason": gaps[i]} for i in sorted(gaps)]
    certs = [{"value": float(values[i]), **certificates[i]} for i in sorted(certificates) if certificates[i]]
    win_list = [{"value": float(values[i]), "windows": [
        {"frequency": [lo, hi], "zeros_counted": c.zeros_counted, "roots_found": c.roots_found,
         "certified": c.certified, "evaluations": c.evaluations} for lo, hi, c in windows[i]]}
        for i in sorted(windows)]
    return rows, len(solved), models, gap_list, certs, win_list


def _sweep_values(values, who, path):
    """The sweep's values as a 1-d float array; ConfigError (input) where they are unusable."""
    try:
        v = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(path, f"{who}: values must be numbers, got {values!r}") from None
    if v.ndim != 1 or v.size == 0:
        raise ConfigError(path, f"{who}: values must be a non-empty 1-d array, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ConfigError(path, f"{who}: values must be finite, got {v[~np.isfinite(v)][:3].tolist()}")
    d = np.diff(v)
    if v.size > 1 and not (np.all(d > 0) or np.all(d < 0)):
        raise ConfigError(path, f"{who}: values must be strictly monotonic (a sweep in one direction)")
    return v


def _check_every(check_every, who):
    try:
        k = int(check_every)
    except (TypeError, ValueError):
        raise ConfigError("check_every", f"{who}: must be an integer >= 1, got {check_every!r}") from None
    if k < 1 or k != check_every:
        raise ConfigError("check_every", f"{who}: must be an integer >= 1, got {check_every!r}")
    return k


def campbell(system, spin_rates, max_frequency: float | None = None, check_every: int = 20) -> CampbellResult:
    """Natural frequencies of ``system`` at each spin rate (rad/s), in a fixed band.

    DERIVATION.md, "Root finding (solve.py, tracking.py)": along a parameter. A spin rate
    that can be solved neither by continuation nor from scratch is a gap
    (``CampbellResult.gaps``, with its reason); the sweep goes on.

    Roots are continued from one spin rate to the next (:func:`track_roots`):
    the first, every ``check_every``-th and the last spin rate are solved
    from scratch (:func:`natural_frequencies`) and merged with the continued
    roots (roots new at a full solve are continued backwards); where roots
    refuse a continuation step, they are re-solved on certified frequency
    windows around them (``CampbellResult.window_solves``), or, where that
    cannot be done, that spin rate is solved from scratch.

    Parameters
    ----------
    system : System
    spin_rates : array_like, rad/s
        In sweep order (usually ascending).
    max_frequency : float, optional
        Band, rad/s; default: that of the highest spin rate.
    check_every : int
        Spacing of the full solves (1: every spin rate from scratch).

    Returns
    -------
    CampbellResult
    """
    from ..paths import set_parameter

    speeds = _sweep_values(spin_rates, "campbell", "spin_rate")
    if np.any(speeds <= 0):
        raise ConfigError("spin_rate", "campbell: spin rates must be > 0 rad/s")
    check_every = _check_every(check_every, "campbell")
    if max_frequency is None:
        max_frequency = RootFinder(set_parameter(system, "spin_rate", speeds.max())).max_frequency
    max_frequency = _band(max_frequency, "campbell")
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        rows, full_solves, models, gaps, certs, wins = _track(system, "spin_rate", speeds, max_frequency, check_every)
    nutation, kept = [], []
    for k, (row, model) in enumerate(zip(rows, models)):
        if row is None:
            continue
        roots, nut, sy = row
        kept.append(k)
        nutation.append(NutationMode(frequency=nut.frequency, growth_rate=nut.growth_rate,
                                     direction=nutation_direction(nut.s, model or ImpedanceModel(sy))))
    return CampbellResult(spin_rates=speeds[kept], roots=[rows[k][0] for k in kept], nutation=nutation,
                          full_solves=full_solves, gaps=gaps,
                          window_solves=[{"spin_rate": w.pop("value"), **w} for w in wins],
                          certificates=[{"spin_rate": c.pop("value"), **c} for c in certs])

