"""Radial rods: the spatial equations (Kulla eq. 9a, 9b) and their impedance (eq. 13, 17, 18).

Dimensionless form (x = s/l in [0, 1], deflections v, w in units of l,
``c = s^2/W^2 - 1`` in the equatorial plane and ``c = s^2/W^2`` in the
meridian plane, ``eps~ = eps (1 + tau s)`` with the Kelvin-Voigt retardation
time tau)::

    eps~ y'''' - T(x) y'' + (rho + x) y' + c y = F(x)            (eq. 9a/9b)
    T(x) = rho (1 - x) + (1 - x^2)/2 + beta (1 + rho)             (tension / (mu l^2 W^2))
    y(0) = y'(0) = y''(1) = 0                                     (eq. 15)
    eps~ y'''(1) - beta (1 + rho) y'(1) - beta c y(1) = -beta F(1)  (tip mass, beta = m/(mu l))

The normalised solutions y* (F = 1) and y** (F = rho + x) give the
deflection integrals of eq. 17, mass-weighted with the tip mass,
``<f> = (int_0^1 f dx + beta f(1)) / (1 + beta)``::

    Z1 = <v*>, Z2 = <v**>, Z3 = <(rho+x) v*>, Z4 = <(rho+x) v**>, Z5..Z8 likewise for w.

They are computed by the ultraspherical spectral method
(:mod:`.ultraspherical`) with an adaptive number of coefficients n: n is
accepted when the integrals with n and 2n coefficients agree to
:data:`TAIL_TOLERANCE`, else raised by 1.5x, up to :data:`MAX_COEFFICIENTS` (then
:class:`~spinstab.errors.NumericalError`: eps below about
:data:`MIN_EPSILON` is refused rather than answered wrongly).
See DERIVATION.md for eq. 18, which the scan lacks.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import scipy.linalg

from ..errors import NumericalError
from . import ultraspherical as us

#: Largest number of Chebyshev coefficients per solve. The root boundary
#: layer of width ~ sqrt(eps / T(0)) needs roughly 30 / (eps / T(0))^(1/4)
#: coefficients; 2048 resolves eps down to about 1e-9.
MAX_COEFFICIENTS = 2048
#: Smallest eps the solver is documented to resolve (2048 coefficients).
MIN_EPSILON = 1e-8
#: Agreement required between the integrals with n and 2n coefficients
#: (relative to max(|Z|, 1 / (1 + |s/W|^2))).
TAIL_TOLERANCE = 1e-13
#: Accepted instead when doubling n no longer reduces the difference (round-off).
ROUNDOFF_FLOOR = 1e-11


#: Undamped batches of at least this many points are solved through one Schur
#: factorisation of the rod operator instead of one LU per point.
SCHUR_MIN_POINTS = 48

#: Largest |s/W| evaluated by the modal expansion of an undamped rod (beyond, the solves as
#: before): up to 32 it agrees with one LU per point to 2e-13 - 5e-12 off the poles and to
#: 2e-10 at 1e-4 from a pole (tests/test_impedance_rod_solvers.py); at |s/W| ~ 100-400 next to the poles of a stiff rod (eps = 2) the two
#: differed by up to 5e-8, and which of them is the better was not settled.
MODAL_MAX_P = 32.0

#: Along a sweep towards smaller eps, coefficient counts are verified at the anchor
#: eps_a = ANCHOR_RATIO^k <= eps (DERIVATION.md, "Coefficient counts along a sweep").
ANCHOR_RATIO = 2.0

#: A rod's modal expansion is built for a batch of at least this many points, or at its
#: second evaluation (one LU per point before).
MODAL_MIN_POINTS = 16

#: Modal expansions of undamped rods: (eps, rho, beta, n) -> (lambda, residues) or None,
#: at most MODAL_CACHE_SIZE (a few kB each).
_MODAL: dict = {}
MODAL_CACHE_SIZE = 1024

#: Verified coefficient counts shared between solvers: (rho, beta, tau W, plane shift,
#: |s/W| bound) -> [(eps, n), ...].
_VERIFIED: dict = {}


class RadialRodSolver:
    """Spectral solver of eq. 9a/9b for one radial rod.

    Parameters
    ----------
    epsilon : float
        EI / (W^2 mu l^4).
    rho : float
        r / l (signed).
    beta : float
        Tip-mass ratio m / (mu l).
    tau_w : float
        Retardation time times spin rate, tau W (dimensionless), >= 0.

    Notes
    -----
    All methods take the dimensionless Laplace variable ``p = s / W``.
    Operators are cached per number of coefficients.
    """

    def __init__(self, epsilon: float, rho: float, beta: float, tau_w: float = 0.0):
        self.epsilon = float(epsilon)
        self.rho = float(rho)
        self.beta = float(beta)
        self.tau_w = float(tau_w)
        self._verified = {}
        self._decoupled_cache = {}
        self._schur = {}
        self._z_calls = 0
        #: root tension T(0) = rho + 1/2 + beta (1 + rho), in mu l^2 W^2
        self.t0 = t0 = rho + 0.5 + beta * (1.0 + rho)
        if t0 <= 0:
            raise NumericalError(f"radial rod with rho = {rho:g}, tip ratio {beta:g} has no tension "
                                 "at its root (it points towards the spin axis); not covered by the theory")
        # first guess of the coefficient count from the boundary-layer width: 14 + 5.6
        # (T0/eps)^(1/4) fits the smallest verified counts of the bundled rods (16 at eps = 19,
        # 28 at 0.026, 80 at 4e-5, 152 at 2.5e-6), rounded up to a multiple of 4 (a power of 2
        # had cost up to 8x in the solves: 64 where 28 verify)
        self._n_guess = _round4(min(MAX_COEFFICIENTS, 14 + 5.6 * (t0 / self.epsilon) ** 0.25))

    # -- operators ------------------------------------------------------------

    def _operators(self, n: int):
        return _operators(self.rho, self.beta, n)

    def _matrices(self, n, p, shift):
        P, Q, R, _, _ = self._operators(n)
        eps_t = self.epsilon * (1.0 + self.tau_w * p)
        c = p * p - shift
        return eps_t[:, None, None] * P + Q + c[:, None, None] * R

    # -- solutions -------------------------------------------------------------

    def _solve_n(self, n, p, shift):
        _, _, _, rhs, g = self._operators(n)
        if self.tau_w == 0.0 and p.size >= SCHUR_MIN_POINTS:
            a = self._solve_schur(n, p * p - shift)
            if np.all(np.isfinite(a)):
                return a, g
        # chunks of at most ~64 MB of matrices
        chunk = max(1, int(4e6 // (n * n)))
        a = np.empty((p.size, n, 2), dtype=complex)
        # undamped on the imaginary axis the operator is real: solve in real arithmetic
        real = self.tau_w == 0.0 and not np.any(p.real)
        for i in range(0, p.size, chunk):
            pc = p[i:i + chunk]
            if real:
                P, Q, R, _, _ = self._operators(n)
                c = -(pc.imag ** 2) - shift
                L = self.epsilon * P + Q + c[:, None, None] * R
            else:
                L = self._matrices(n, pc, shift)
            a[i:i + chunk] = np.linalg.solve(L, np.broadcast_to(rhs, L.shape[:-1] + (2,)))
        if not np.all(np.isfinite(a)):
            bad = p[~np.isfinite(a).all(axis=(1, 2))][:3] * 1.0
            raise NumericalError(f"radial rod solve gave a non-finite result (eps = {self.epsilon:g}, "
                                 f"rho = {self.rho:g}, n = {n}) at s/W = {bad}: a decoupled rod frequency "
                                 "(a pole of A)?")
        return a, g

    def _schur_rhs(self, n):
        """M^-1 [R, F] with M = eps P + Q (n x (n + 2)), for the Schur factorisations."""
        P, Q, R, rhs, _ = self._operators(n)
        return np.linalg.solve(self.epsilon * P + Q, np.hstack([R, rhs]))

    def _solve_schur(self, n, c):
        """Undamped solutions at many c = p^2 - shift by one Schur factorisation (both planes).

        L = M + c R with M = eps P + Q, so L^-1 F = (I + c B)^-1 M^-1 F with
        B = M^-1 R = U T U^H (complex Schur form; the real one, with 2x2
        blocks, where every c is real, as on the imaginary and real axes):
        one back substitution in T per point, vectorised over the points
        (orthogonal reduction, as stable as the direct solve; agreement with
        it to round-off is tested). Returns (len(c), n, 2) coefficients.
        """
        c = np.asarray(c, dtype=complex)
        fac = None
        if not np.any(c.imag):
            # on the imaginary axis c is real: real arithmetic when B's eigenvalues (the
            # undamped rod's decoupled frequencies) are all real, i.e. T has no 2x2 blocks
            fac = self._schur.get((n, "real"), False)
            if fac is False:
                X = self._schur_rhs(n)
                T, U = scipy.linalg.schur(X[:, :n], output="real")
                fac = self._schur[(n, "real")] = (T, U, U.T @ X[:, n:])
        if fac is None:
            fac = self._schur.get(n)
            if fac is None:
                X = self._schur_rhs(n)
                T, U = scipy.linalg.schur(X[:, :n], output="complex")
                fac = self._schur[n] = (T, U, U.conj().T @ X[:, n:])
        T, U, b = fac
        # rows of Y: coefficients; columns: (point, solution) pairs, so that each step of
        # the back substitution is one matrix-vector product over all points
        c2 = np.repeat(c.real if np.isrealobj(T) else c, 2)
        Y = np.empty((n, c2.size), dtype=T.dtype)
        bb = np.tile(b, (1, c2.size // 2))
        sub = np.diag(T, -1) if np.isrealobj(T) else np.zeros(n - 1)
        with np.errstate(divide="ignore", invalid="ignore"):
            i = n - 1
            while i >= 0:
                if i > 0 and sub[i - 1] != 0.0:
                    # a 2x2 block of the real Schur form (a complex pair of eigenvalues):
                    # (I + c T[i-1:i+1, i-1:i+1]) y = r solved in closed form per point
                    r0 = bb[i - 1] - c2 * (T[i - 1, i + 1:] @ Y[i + 1:])
                    r1 = bb[i] - c2 * (T[i, i + 1:] @ Y[i + 1:])
                    a11, a12 = 1.0 + c2 * T[i - 1, i - 1], c2 * T[i - 1, i]
                    a21, a22 = c2 * T[i, i - 1], 1.0 + c2 * T[i, i]
                    det = a11 * a22 - a12 * a21
                    Y[i - 1] = (a22 * r0 - a12 * r1) / det
                    Y[i] = (a11 * r1 - a21 * r0) / det
                    i -= 2
                else:
                    Y[i] = (bb[i] - c2 * (T[i, i + 1:] @ Y[i + 1:])) / (1.0 + c2 * T[i, i])
                    i -= 1
        return (U @ Y).reshape(n, -1, 2).transpose(1, 0, 2)

    def coefficients_needed(self, pmax: float, shift: float) -> int:
        """Number of Chebyshev coefficients that resolves |s/W| <= pmax in one plane.

        n is accepted when the mass-weighted integrals with n and 2n
        coefficients agree to :data:`TAIL_TOLERANCE` at s/W = 0 and at
        s/W = pmax exp(j (pi/2 - 0.1)): just off the imaginary axis, where no
        pole amplifies round-off, and at the largest modulus, which sets the
        resolution. Results are remembered per plane, and across solvers of
        the same (rho, beta, tau W, plane, pmax): DERIVATION.md, "Root finding",
        radial rods, "coefficient counts along a sweep".
        """
        key = (shift,)
        for pm, n in self._verified.get(key, ()):
            if pmax <= pm:
                return n
        # A rod of the same rho, beta, damping and band, verified at an eps no larger than
        # this one, needs at least as many coefficients (the root boundary layer, of width
        # ~ sqrt(eps), only widens with eps): reuse its n (sweeps of spin or stiffness) when
        # its eps is within a factor 2 (a much stiffer rod's n would cost more than a check)
        gkey = (self.rho, self.beta, self.tau_w, shift, pmax)
        entries = _VERIFIED.get(gkey, ())
        known = [n for e, n in entries if 0.5 * self.epsilon <= e <= self.epsilon]
        if known:
            n = min(known)
        elif any(e > self.epsilon for e, _ in entries):
            # a sweep towards smaller eps (rising spin, falling stiffness), where no earlier
            # count applies: verify at the anchor eps_a <= eps on the grid ANCHOR_RATIO^k
            # instead, so that the next rods down to eps_a reuse the count (one check per
            # factor ANCHOR_RATIO in eps instead of one per rod; every plane and band of a rod
            # on the same anchor, hence mostly one n); the anchor's n is at least this rod's
            # (above)
            k = np.floor(np.log(self.epsilon) / np.log(ANCHOR_RATIO))
            anchor = min(float(ANCHOR_RATIO ** k), self.epsilon)
            try:
                n = RadialRodSolver(anchor, self.rho, self.beta, self.tau_w)._verify(pmax, shift, gkey)
            except NumericalError:
                n = self._verify(pmax, shift, gkey)  # the anchor too thin: this rod's own count
        else:
            n = self._verify(pmax, shift, gkey)
        self._verified.setdefault(key, []).append((pmax, n))
        self._verified[key].sort()
        return n

    def _verify(self, pmax: float, shift: float, gkey) -> int:
        """The smallest n of the 1.5x ladder from the first guess that verifies (n against 2n)
        at this rod's eps; remembered under ``gkey`` in :data:`_VERIFIED`."""
        # test point 0.1 rad to the right of the imaginary axis: off the (undamped and damped)
        # poles, but not so far that the cable-like solutions grow like exp(|s|/W / sqrt(T))
        # (at 45 degrees they did, and round-off then hid the resolution)
        test = np.array([0.0, pmax * np.exp(1j * (0.5 * np.pi - 0.1))]) if pmax > 0 else np.zeros(1)
        # always from the first guess: a ladder started at another plane's or band's count
        # lacks the rung below, whose difference tells a round-off floor from a slow
        # convergence, and climbs where round-off grows with n (a heavily tensioned wire:
        # 164 coefficients verify from the guess, a start at 372 climbed to 1260 and failed)
        n = self._n_guess
        prev = np.inf
        history = []
        while True:
            a, g = self._solve_n(n, test, shift)
            if 2 * n > MAX_COEFFICIENTS:
                raise NumericalError(self._unresolved(n, pmax, history))
            a2, g2 = self._solve_n(2 * n, test, shift)
            z1, z2 = g @ a, g2 @ a2  # (len(test), 2 functionals, 2 solutions)
            # relative to |Z|, but never finer than the rigid-rod scale 1/(1 + |s/W|^2): for a
            # stiff rod (Z ~ 1/eps) the elastic part is then resolved far below what it adds
            # to A next to the rigid-rod terms, and round-off (~ 1e-16 eps relative in Z) is
            # not chased
            zscale = np.maximum(np.abs(z2).max(axis=(1, 2)), 1.0 / (1.0 + np.abs(test) ** 2))[:, None, None]
            diff = float(np.max(np.abs(z1 - z2) / zscale))
            history.append((n, diff))
            # converged, or at the round-off floor (no longer decreasing, below ROUNDOFF_FLOOR),
            # or below the floor where the next rung (1.5 n) would have no 2n to check against:
            # n, verified against 2n to the floor, is the best the ladder gives (a heavily
            # tensioned wire, e.g. eps = 3.9e-6 with a tip of 3.75 rod masses: 6.4e-13 at n = 1020)
            top = 2 * _round4(1.5 * n) > MAX_COEFFICIENTS
            if diff <= TAIL_TOLERANCE or (diff <= ROUNDOFF_FLOOR and (diff > 0.3 * prev or top)):
                entries = _VERIFIED.setdefault(gkey, [])
                entries.append((self.epsilon, n))
                del entries[:-64]
                return n
            # next candidate 1.5 n: the solve cost grows like n^3, so the count found stays
            # within 1.5x of the smallest that verifies
            n, prev = _round4(1.5 * n), diff

    def _unresolved(self, n, pmax, history) -> str:
        """The message of a rod that n coefficients do not resolve, naming the likely cause."""
        diffs = [d for _, d in history]
        where = (f"radial rod not resolved with {n} Chebyshev coefficients at |s/W| up to {pmax:.3g} "
                 f"(eps = {self.epsilon:.3g}, rho = r/l = {self.rho:.3g}, tip mass ratio m/(mu l) = "
                 f"{self.beta:.3g})" + ("; n vs 2n differ by " + ", ".join(f"{d:.1e}" for d in diffs[-3:])
                                         if diffs else ""))
        stalled = len(diffs) >= 2 and diffs[-1] > 0.3 * min(diffs[:-1])
        if self.rho > 1e3:
            cause = (f"the rod is {self.rho:.3g} times shorter than its root radius: too short to model as "
                     "an elastic rod (leave it out or count it into the hub's inertia)")
        elif stalled and self.beta > 10:
            cause = (f"round-off: the tip mass is {self.beta:.3g} times the rod's own mass, so the rod's "
                     "own contribution drowns in the tip mass's (the discretisation no longer converges)")
        elif stalled:
            cause = "round-off: the n and 2n results stopped converging (ill-conditioned rod parameters)"
        elif self.epsilon < 1e-3 and pmax <= 64:
            t0 = self.t0
            cause = (f"the root boundary layer is too thin: eps >= {MIN_EPSILON:g} is supported for a bare rod "
                     f"(width ~ sqrt(eps / T0) = {np.sqrt(MIN_EPSILON / 0.5):.1g} of the length), this one's is "
                     f"{np.sqrt(self.epsilon / t0):.2g} with the root tension T0 = rho + 1/2 + beta (1 + rho) = "
                     f"{t0:.3g} (a tip mass raises it)")
        else:
            cause = (f"the frequency asked for (|s| up to {pmax:.3g} W) is beyond the range this rod "
                     "resolves; ask for a narrower band")
        return f"{where}: {cause}"

    def _solve(self, p, shift):
        """Coefficients (len(p), n, 2) of y*, y** for one plane, and n."""
        pmax = float(np.abs(p).max()) if p.size else 0.0
        # round the verified range up, so that nearby calls reuse it
        pmax = 2.0 ** np.ceil(np.log2(pmax)) if pmax > 0 else 0.0
        n = self.coefficients_needed(pmax, shift)
        return self._solve_n(n, p, shift)[0], n

    def _solve_both(self, p):
        """Both planes' coefficients in one batched solve (few points, damped or off the axes).

        The matrices of :meth:`_solve` per plane (summed in another order: equal
        to round-off) and one LAPACK call instead of two; None where the
        per-plane paths apply (Schur batches, real arithmetic, different
        coefficient counts).
        """
        if p.size == 0 or (self.tau_w == 0.0 and (p.size >= SCHUR_MIN_POINTS or not np.any(p.real))):
            return None
        pmax = float(np.abs(p).max())
        pmax = 2.0 ** np.ceil(np.log2(pmax)) if pmax > 0 else 0.0
        n = self.coefficients_needed(pmax, 1.0)
        if self.coefficients_needed(pmax, 0.0) != n or 2 * p.size * n * n > 4e6:
            return None
        _, _, _, rhs, _ = self._operators(n)
        pp = np.concatenate([p, p])
        shift = np.repeat([1.0, 0.0], p.size)
        PR, Q = _stacked_operators(self.rho, self.beta, n)
        # L = eps~ P + c R + Q for all points as one (2m x 2) @ (2 x n^2) product
        L = (np.stack([self.epsilon * (1.0 + self.tau_w * pp), pp * pp - shift], axis=1) @ PR).reshape(-1, n, n)
        L += Q
        a = np.linalg.solve(L, np.broadcast_to(rhs, L.shape[:-1] + (2,)))
        if not np.all(np.isfinite(a)):
            return None  # the per-plane path reports it
        return (a[:p.size], n), (a[p.size:], n)

    def z_integrals(self, p) -> np.ndarray:
        """Deflection integrals Z1..Z8 (eq. 17 with tip mass) at p = s/W.

        Parameters
        ----------
        p : complex or array_like of complex
            Dimensionless Laplace variable s / W.

        Returns
        -------
        ndarray, complex, shape np.shape(p) + (8,)
        """
        p = np.asarray(p, dtype=complex)
        flat = p.reshape(-1)
        out = np.empty((flat.size, 8), dtype=complex)
        if self.tau_w == 0.0 and flat.size:
            self._z_calls += 1
            # the expansion once it exists, or once it pays: a batch of points or a second call
            # (a margin matrix at s = 0 is one point per rod, where one LU costs a fraction of
            # the eigendecomposition: 4 ms against 0.13 s at n = 450)
            if self._z_modal(flat, out, build=flat.size >= MODAL_MIN_POINTS or self._z_calls > 1):
                return out.reshape(p.shape + (8,))
        both = self._solve_both(flat)
        for plane, shift in ((0, 1.0), (1, 0.0)):
            a, n = both[plane] if both else self._solve(flat, shift)
            g = self._operators(n)[4]
            # (<y*>, <y**>, <(rho+x) y*>, <(rho+x) y**>)
            out[:, 4 * plane + 0] = a[:, :, 0] @ g[0]
            out[:, 4 * plane + 1] = a[:, :, 1] @ g[0]
            out[:, 4 * plane + 2] = a[:, :, 0] @ g[1]
            out[:, 4 * plane + 3] = a[:, :, 1] @ g[1]
        return out.reshape(p.shape + (8,))

    def _z_modal(self, flat, out, build: bool = True) -> bool:
        """Z1..Z8 of an undamped rod from its modal expansion (in place; False: not used).

        DERIVATION.md, "Root finding (solve.py, tracking.py)": radial rods, the modal expansion.
        Undamped, L(c) = M + c R with M = eps P + Q and c = p^2 - shift (both planes),
        so <f, L^-1 F> = sum_k r_k / (1 + c lambda_k) with B = M^-1 R = V diag(lambda) V^-1
        and r_k = (g V)_k (V^-1 M^-1 F)_k: O(n) per point once B is decomposed (one
        eigendecomposition per (eps, rho, beta, n), :meth:`_modal`), instead of one LU
        (O(n^3)) or one back substitution (O(n^2)) per point. False (the solves as
        before) where the expansion is unavailable, a point sits on a pole (the LU
        path then reports it), |s/W| exceeds :data:`MODAL_MAX_P`, or the expansion is not
        built yet and ``build`` is False.
        """
        pmax = float(np.abs(flat).max())
        if not pmax <= MODAL_MAX_P:
            return False
        pmax = 2.0 ** np.ceil(np.log2(pmax)) if pmax > 0 else 0.0
        # one expansion for both planes, with the larger of their counts (more coefficients
        # than a plane needs only resolve it further): one eigendecomposition per rod
        n = max(self.coefficients_needed(pmax, 1.0), self.coefficients_needed(pmax, 0.0))
        if not build and (self.epsilon, self.rho, self.beta, n) not in _MODAL:
            return False
        modal = self._modal(n)
        if modal is None:
            return False
        lam, res = modal
        for plane, shift in enumerate((1.0, 0.0)):
            c = flat * flat - shift
            with np.errstate(divide="ignore", invalid="ignore"):
                z = (1.0 / (1.0 + c[:, None] * lam[None, :])) @ res
            if not np.all(np.isfinite(z)):
                return False
            # c real (s on the imaginary or the real axis): L is real and so is Z; the
            # complex eigenpairs' terms leave round-off in Im Z, dropped (the LU path solves
            # these in real arithmetic)
            real = c.imag == 0
            z[real] = z[real].real
            out[:, 4 * plane:4 * plane + 4] = z
        return True

    def _modal_poles(self, n):
        """Meridian decoupled frequencies omega / W of the modal expansion with n coefficients
        (ascending; None where the rod is damped or the expansion is unavailable).

        Meridian plane c = p^2 = -(omega/W)^2, so 1 + c lambda_k = 0 at (omega/W)^2 = 1/lambda_k.
        """
        if self.tau_w != 0.0:
            return None
        modal = self._modal(n)
        if modal is None:
            return None
        lam = modal[0]
        real = (np.abs(lam.imag) <= 1e-12 * np.abs(lam)) & (lam.real > 0)
        return np.sort(1.0 / np.sqrt(lam[real].real))

    def _modal(self, n):
        """(lambda (n,), residues (n, 4)) of the undamped rod with n coefficients, or None.

        Residue columns in the order of Z's plane block: <y*>, <y**>, <(rho+x) y*>,
        <(rho+x) y**>. The eigenvalues of B = M^-1 R carry an absolute error
        ~ 1e-16 |B| kappa, large relative to the small lambda_k of the high modes
        (5e-11 in the poles of SciSpin-1's booms at 0.3 rad/s); each is refined by the
        two-sided Rayleigh quotient of the pencil, lambda_k = (z_k R x_k) / (z_k M x_k)
        with x_k = V e_k and z_k = e_k^T V^-1 M^-1 (M and R used as they are, B not
        formed): the poles then equal the Halley-refined decoupled frequencies to
        ~1e-15. Cached per (eps, rho, beta, n) across solvers (the damped and undamped
        models of an undamped system build equal solvers; the :data:`MODAL_CACHE_SIZE` most
        recently built are kept). None where the expansion
        does not reproduce the LU solve to 1e-13 (relative to |Z|) at p = 0.5 j and
        2 j, or the eigendecomposition fails.
        """
        key = (self.epsilon, self.rho, self.beta, n)
        hit = _MODAL.get(key, False)
        if hit is not False:
            return hit
        P, Q, R, rhs, g = self._operators(n)
        result = None
        try:
            M = self.epsilon * P + Q
            X = np.linalg.solve(M, np.hstack([R, rhs]))
            lam, V = np.linalg.eig(X[:, :n])
            Vi = np.linalg.inv(V)
            Zr = np.linalg.solve(M.T, Vi.T).T          # rows z_k = e_k^T V^-1 M^-1
            lam = np.sum(Zr * (R @ V).T, axis=1) / np.sum(Zr * (M @ V).T, axis=1)
            right = Vi @ X[:, n:]                      # (n, 2): V^-1 M^-1 F
            left = g @ V                               # (2 functionals, n)
            res = np.stack([left[0] * right[:, 0], left[0] * right[:, 1],
                            left[1] * right[:, 0], left[1] * right[:, 1]], axis=1)
            test = np.array([0.5j, 2.0j])
            ok = bool(np.all(np.isfinite(res)) and np.all(np.isfinite(lam)))
            for shift in (1.0, 0.0):
                if not ok:
                    break
                c = test * test - shift
                zm = (1.0 / (1.0 + c[:, None] * lam[None, :])) @ res
                a = self._solve_n(n, test, shift)[0]
                zl = np.stack([a[:, :, 0] @ g[0], a[:, :, 1] @ g[0], a[:, :, 0] @ g[1], a[:, :, 1] @ g[1]], axis=1)
                ok = bool(np.all(np.abs(zm - zl) <= 1e-13 * np.abs(zl).max(axis=1, keepdims=True)))
            if ok:
                result = (lam, res)
        except (np.linalg.LinAlgError, NumericalError):
            result = None
        # least recently built first out (a clear-all had dropped a sweep's own expansions when
        # an earlier sweep of another craft had filled the table: rebuilt at its checkpoints)
        while len(_MODAL) >= MODAL_CACHE_SIZE:
            del _MODAL[next(iter(_MODAL))]
        _MODAL[key] = result
        return result

    def deflections(self, p, x, plane: str = "equatorial") -> np.ndarray:
        """Normalised deflections (y*, y**) at points x in [0, 1], shape (len(x), 2).

        Parameters
        ----------
        p : complex
            s / W.
        x : array_like of float
        plane : {"equatorial", "meridian"}
        """
        shift = {"equatorial": 1.0, "meridian": 0.0}[plane]
        a, _ = self._solve(np.array([complex(p)]), shift)
        return np.stack([us.evaluate(a[0, :, 0], x), us.evaluate(a[0, :, 1], x)], axis=-1)

    # -- decoupled frequencies -----------------------------------------------------

    def decoupled(self, plane: str, count: int = 3) -> np.ndarray:
        """Lowest ``count`` undamped decoupled frequencies omega / W (the poles of A).

        Rod clamped to a hub spinning at W about an inertially fixed axis;
        meridian plane = flapwise (out of plane), equatorial = in-plane.
        The equatorial operator is the meridian one shifted by the
        centrifugal softening (c = s^2/W^2 - 1 instead of s^2/W^2, tip row
        included), so omega_eq^2 = omega_mer^2 - W^2 exactly: only the
        meridian problem is solved.

        Returns
        -------
        ndarray of float, shape (count,)
            omega / W, ascending.

        Raises
        ------
        NumericalError
            If an equatorial frequency would be imaginary (a statically
            unstable rod, which a radial rod pointing outwards never is).
        """
        if plane not in ("equatorial", "meridian"):
            raise ValueError(f"plane must be 'equatorial' or 'meridian', got {plane!r}")
        mer = self._meridian_frequencies(max(count, 4))[:count]
        if plane == "meridian":
            return mer.copy()
        if np.any(mer ** 2 <= 1.0):
            raise NumericalError(f"radial rod (eps = {self.epsilon:g}, rho = {self.rho:g}) is statically "
                                 "unstable in the equatorial plane")
        return np.sqrt(mer ** 2 - 1.0)

    def _meridian_frequencies(self, count):
        """Lowest ``count`` meridian decoupled frequencies omega / W, ascending (cached per count).

        In the rod's own units nu = omega^2 mu l^4 / EI = (omega/W)^2 / eps is an
        eigenvalue of the pencil eps^-1 L = A - nu R (eq. 9b at c = -(omega/W)^2).

        1. Estimates: the largest eigenvalues of pencil(0)^-1 R are 1/nu (about
           1e-10 relative: the eigensolver loses digits to the conditioning).
        2. Refinement to machine precision: Halley's method (one LU per step, about
           one step) on the reciprocal of a generic response,
           q(nu) = 1 / (u^T (A - nu R)^-1 b), which has a simple zero at each
           eigenvalue (the BVP solves are accurate where the eigensolver is not);
           see :meth:`_meridian_zero`.
        """
        cached = self._decoupled_cache.get(count)
        if cached is not None:
            return cached
        # 1. estimates: eigenvalues of pencil(0)^-1 R are 1/nu. (QZ on the singular pencil
        #    itself loses the low modes to the spurious infinite ones.) R's first three rows
        #    are zero, so R pencil(0)^-1 (similar to pencil(0)^-1 R up to those zeros) is
        #    block lower triangular: its nonzero eigenvalues are those of the trailing
        #    (n0 - 3) x (n0 - 3) block.
        n0 = max(self.coefficients_needed(0.0, 0.0), 8 * count + 8)
        A, R = self._meridian_pencil(n0)
        X = np.linalg.solve(A.T, R[3:].T)[3:].T
        wr, wi, _, _, info = scipy.linalg.lapack.dgeev(X, compute_vl=0, compute_vr=0)
        inv = wr + 1j * wi if info == 0 else scipy.linalg.eigvals(X)  # (the latter raises)
        nu = 1.0 / inv[np.abs(inv) > 1e-300]
        nu = np.sort(nu[(nu.real > 0) & (np.abs(nu.imag) <= 1e-6 * np.abs(nu))].real)[:count]
        if len(nu) < count:
            raise NumericalError(f"radial rod: only {len(nu)} of {count} decoupled frequencies found "
                                 f"(eps = {self.epsilon:g}, rho = {self.rho:g}, n = {n0})")
        # the refinement uses the number of coefficients verified up to the highest frequency
        n = self.coefficients_needed(2.0 ** np.ceil(np.log2(np.sqrt(nu[-1] * self.epsilon) * 1.1)), 0.0)
        if n != n0:
            A, R = self._meridian_pencil(n)
        # 2. refine each to machine precision
        u, b = self._generic_vectors(n)
        out = np.sqrt(np.array([self._meridian_zero(A, R, u, b, x) for x in nu]) * self.epsilon)
        self._decoupled_cache[count] = out
        return out

    def decoupled_near(self, estimates, plane: str) -> np.ndarray:
        """Undamped decoupled frequencies omega / W next to close estimates (no eigensolver).

        For following the poles along a parameter sweep: each estimate
        (omega / W, ascending, e.g. extrapolated from neighbouring parameter
        values) is refined by Halley's method on the meridian pencil
        (:meth:`_meridian_zero`, the refinement :meth:`decoupled` uses, with the
        same number of coefficients). Where a refined value lies more than 20%
        from its estimate or two coincide, the estimates were not close enough
        and :meth:`decoupled` is returned instead.

        Parameters
        ----------
        estimates : array_like of float, shape (m,)
        plane : {"equatorial", "meridian"}

        Returns
        -------
        ndarray of float, shape (m,)
        """
        est = np.asarray(estimates, dtype=float)
        if plane not in ("equatorial", "meridian"):
            raise ValueError(f"plane must be 'equatorial' or 'meridian', got {plane!r}")
        mer_est = est if plane == "meridian" else np.sqrt(est ** 2 + 1.0)
        if est.size == 0 or not np.all(np.isfinite(mer_est) & (mer_est > 0)):
            return self.decoupled(plane, est.size)
        n = self.coefficients_needed(2.0 ** np.ceil(np.log2(mer_est.max() * 1.1)), 0.0)
        poles = self._modal_poles(n)
        if poles is not None and poles.size:
            # undamped: the expansion's poles (Rayleigh-refined, equal to Halley's to ~1e-15),
            # the nearest to each estimate
            mer = poles[np.argmin(np.abs(poles[None, :] - mer_est[:, None]), axis=1)]
        else:
            A, R = self._meridian_pencil(n)
            u, b = self._generic_vectors(n)
            mer = np.sqrt(np.array([self._meridian_zero(A, R, u, b, x * x / self.epsilon) for x in mer_est])
                          * self.epsilon)
        if not (np.all(np.abs(mer / mer_est - 1.0) <= 0.2) and np.all(np.diff(mer) > 1e-9 * mer[1:])):
            return self.decoupled(plane, est.size)
        return mer if plane == "meridian" else np.sqrt(mer ** 2 - 1.0)

    @staticmethod
    @lru_cache(maxsize=32)
    def _generic_vectors(n):
        """Fixed generic (u, b) of length n for q (b is zero in the three homogeneous boundary rows)."""
        rng = np.random.default_rng(12345)
        u, b = rng.standard_normal(n), rng.standard_normal(n)
        b[:3] = 0.0
        u.flags.writeable = b.flags.writeable = False
        return u, b

    def _meridian_pencil(self, n):
        """(A, R) with A - nu R = eps^-1 L at (omega/W)^2 = nu eps (meridian plane), n coefficients.

        The three homogeneous boundary rows (in Q, where R is zero) are left unscaled.
        """
        P, Q, R, _, _ = self._operators(n)
        A = P + Q / self.epsilon
        A[:3] = Q[:3]
        return A, R

    @staticmethod
    def _meridian_zero(A, R, u, b, x, offset=3e-8, maxit=30):
        """The zero of q(nu) = 1 / (u^T (A - nu R)^-1 b) next to the estimate x (Halley steps).

        With f = 1/q and M = A - nu R at nu = c: f = u^T z, f' = y^T R z and
        f'' = 2 y^T R M^-1 R z (z = M^-1 b, y = M^-T u), all from one LU of M. The
        Newton step is s = -q/q' = f/f', the curvature C = q''/(2 q') =
        f''/(2 f') - f'/f, and Halley's step, s / (1 + C s), has an error of
        third order, ~ C^2 |s|^3. Three measures make the result the zero of the
        pencil to a few 1e-16 relative (checked against it in extended precision):

        - M is evaluated at c = x (1 + ``offset``), off the eigenvalue by much
          more than the LU's round-off moves it (near the eigenvalue that
          round-off dominates the step: ~1e-14 scatter, up to ~1e-11 for an
          over-resolved stiff rod), and close enough for one Halley step;
        - y gets two steps of iterative refinement against M before s is formed
          (unrefined, the result scatters by ~1e-14, ~1e-12 with a tip mass at
          lambda ~ 100);
        - C comes from the unrefined y, consistent with z (the cancellation in
          f''/(2 f') - f'/f needs that).

        A step is accepted when C^2 |s|^3 <= 1e-16 relative, |s| <= 1e-6 and
        |s| >= 0.3 ``offset`` (c was well off the eigenvalue): from an
        eigensolver estimate good to ~1e-10, the first step. Otherwise the
        iteration goes on from the new value, up to ``maxit`` steps (or stops at
        an exactly singular M or a non-finite step), and returns its last value.
        """
        getrf, getrs = scipy.linalg.lapack.dgetrf, scipy.linalg.lapack.dgetrs
        for _ in range(maxit):
            c = x * (1.0 + offset)
            M = A - c * R
            lu, piv, info = getrf(M)
            if info != 0:  # an exactly singular pencil: c is the eigenvalue
                return c
            z = getrs(lu, piv, b)[0]
            y = getrs(lu, piv, u, trans=1)[0]
            Rz = R @ z
            f, f1 = u @ z, y @ Rz
            curv = y @ (R @ getrs(lu, piv, Rz)[0]) / f1 - f1 / f
            for _ in range(2):
                y = y + getrs(lu, piv, u - M.T @ y, trans=1)[0]
            step = f / (y @ Rz)
            if not np.isfinite(step):
                return x
            x = c + step / (1.0 + curv * step)
            if (0.3 * offset * abs(x) <= abs(step) <= 1e-6 * abs(x)
                    and curv * curv * abs(step) ** 3 <= 1e-16 * abs(x)):
                return x
        return x

    def damped_pole(self, omega_over_w: float, plane: str) -> complex:
        """The damped decoupled root p = s/W near the undamped frequency omega/W.

        Secant iteration in the complex plane on the reciprocal of a generic
        response of the rod, eps (1 + tau_w p) P + Q + (p^2 - shift) R (a
        quadratic eigenvalue of the damped rod): from the first-order estimate in
        the damping, else continued from p = j omega/W in damping steps.
        """
        shift = {"equatorial": 1.0, "meridian": 0.0}[plane]
        n = max(self.coefficients_needed(2.0 ** np.ceil(np.log2(max(omega_over_w, 1e-3))), shift), 48)
        x = 1j * omega_over_w
        if self.tau_w == 0.0:
            return x
        P, Q, R, _, _ = self._operators(n)
        # 1. one secant solve at full damping from the first-order estimate
        #    p1 = j nu + tau_w dp/dtau, dp/dtau = -eps (y^T P x) / (2 y^T R x) with x, y the
        #    right and left null vectors of the undamped rod operator at p = j nu (one LU, real),
        #    accepted when it lands within a quarter of the first-order shift of p1 (the
        #    second-order term is that much smaller): the mode is then the continued one
        try:
            lu = scipy.linalg.lu_factor(self.epsilon * P + Q + (-(omega_over_w ** 2) * (1 + 1e-10) - shift) * R,
                                        check_finite=False)
            u, b = self._generic_vectors(n)
            xr, yl = scipy.linalg.lu_solve(lu, b), scipy.linalg.lu_solve(lu, u, trans=1)
            dp = -self.epsilon * (yl @ (P @ xr)) / (2.0 * (yl @ (R @ xr)))
        except (ValueError, np.linalg.LinAlgError):
            dp = np.nan
        if np.isfinite(dp) and dp != 0:
            p1 = x + self.tau_w * dp

            def full(p):
                return self.epsilon * (1.0 + self.tau_w * p) * P + Q + (p * p - shift) * R

            y, ok = _secant_zero(_reciprocal_response(full, n), p1, p1 * (1 + 1e-7), tol=1e-14, maxit=50)
            if ok and abs(y - p1) <= 0.25 * abs(p1 - x):
                return complex(y)
        ok = True
        # 2. else continued from the undamped frequency in steps of the damping (8 per unit
        #    of tau omega): a single secant solve from j nu at full damping can land on another mode
        steps = 8 * max(1, int(np.ceil(self.tau_w * omega_over_w)))
        for alpha in np.linspace(0.0, 1.0, steps + 1)[1:]:
            tw = self.tau_w * alpha

            def matrix(p, tw=tw):
                return self.epsilon * (1.0 + tw * p) * P + Q + (p * p - shift) * R

            x, ok = _secant_zero(_reciprocal_response(matrix, n), x, x * (1 + 1e-7), tol=1e-14, maxit=50)
            if not ok:
                break
        if not ok:
            raise NumericalError(f"damped decoupled frequency near {omega_over_w:g} W not converged "
                                 f"(eps = {self.epsilon:g}, tau W = {self.tau_w:g})")
        return complex(x)

    def refine_poles(self, p0, planes) -> tuple:
        """The damped decoupled roots p = s/W nearest close estimates p0 (one vectorised secant solve).

        For tracking poles along a parameter sweep (the estimates extrapolated
        from neighbouring parameter values): the secant iteration of
        :meth:`damped_pole`'s last damping step on the reciprocal of a generic
        response, for all estimates together (one batched solve per
        iteration), with the coefficient count verified for the largest |p0|.

        Parameters
        ----------
        p0 : array_like of complex, shape (m,)
        planes : sequence of {"equatorial", "meridian"}, length m

        Returns
        -------
        p : ndarray of complex, shape (m,)
        converged : ndarray of bool, shape (m,)
        """
        x1 = np.atleast_1d(np.asarray(p0, dtype=complex)).copy()
        shift = np.array([{"equatorial": 1.0, "meridian": 0.0}[pl] for pl in planes])
        pmax = 2.0 ** np.ceil(np.log2(max(np.abs(x1).max(), 1e-3)))
        n = max(self.coefficients_needed(pmax, sh) for sh in set(shift.tolist()))
        poles = self._modal_poles(n)
        if poles is not None and poles.size and not np.any(x1.real):
            # undamped (the poles on the imaginary axis): the expansion's poles, nearest to
            # each estimate in its plane (omega_eq^2 = omega_mer^2 - W^2), no iteration
            w = np.sqrt(np.maximum(poles[None, :] ** 2 - shift[:, None], 0.0))
            k = np.argmin(np.abs(w - np.abs(x1.imag)[:, None]), axis=1)
            out = 1j * np.sign(np.where(x1.imag == 0, 1.0, x1.imag)) * w[np.arange(x1.size), k]
            # the secant's answer to ~1e-13: it converges to the pole next to a close estimate
            return out, np.abs(out - x1) <= 0.25 * np.abs(x1)
        P, Q, R, _, _ = self._operators(n)
        u, b = self._generic_vectors(n)

        def q(x, sel):
            L = (self.epsilon * (1.0 + self.tau_w * x))[:, None, None] * P + Q \
                + (x * x - shift[sel])[:, None, None] * R
            return 1.0 / (np.linalg.solve(L, np.broadcast_to(b[:, None], L.shape[:-1] + (1,)))[..., 0] @ u)

        every = np.arange(x1.size)
        x0 = x1 * (1 + 1e-7)
        f0, f1 = q(x0, every), q(x1, every)
        done = np.zeros(x1.shape, bool)
        for _ in range(50):
            act = ~done & (f1 != f0)
            if not act.any():
                break
            i = every[act]
            x2 = x1[i] - f1[i] * (x1[i] - x0[i]) / (f1[i] - f0[i])
            # a step below the tolerance is the last: its end point is not evaluated
            last = np.abs(x2 - x1[i]) <= 1e-13 * np.abs(x2)
            x0[i], f0[i], x1[i] = x1[i], f1[i], x2
            done[i[last]] = True
            if not last.all():
                f1[i[~last]] = q(x2[~last], i[~last])
        return x1, done

def _round4(x) -> int:
    """x rounded up to a multiple of 4 (coefficient counts), at least 16."""
    return int(max(16, 4 * np.ceil(x / 4)))


def _reciprocal_response(matrix, n):
    """x -> 1 / (u^T matrix(x)^-1 b) for fixed generic u, b: a simple zero at each eigenvalue.

    (b has zeros in the three homogeneous boundary rows.)
    """
    u, b = RadialRodSolver._generic_vectors(n)
    return lambda x: 1.0 / (u @ np.linalg.solve(matrix(x), b))


def _secant_zero(q, x1, x0, tol, maxit):
    """Secant iteration on scalar q from (x0, x1); returns (x, converged)."""
    f0, f1 = q(x0), q(x1)
    for _ in range(maxit):
        if f1 == f0:
            break
        x0, x1 = x1, x1 - f1 * (x1 - x0) / (f1 - f0)
        f0, f1 = f1, q(x1)
        if abs(x1 - x0) <= tol * abs(x1):
            return x1, True
    return x1, False


@lru_cache(maxsize=64)
def _stacked_operators(rho: float, beta: float, n: int):
    """(P and R stacked as a complex (2, n*n) array, Q): L = [eps~, c] @ PR + Q for many points."""
    P, Q, R, _, _ = _operators(rho, beta, n)
    PR = np.stack([P, R]).reshape(2, n * n).astype(complex)
    PR.flags.writeable = False
    return PR, Q


@lru_cache(maxsize=16)
def _ode_operators(rho: float, beta: float, size: int):
    """The ODE's operators of eq. 9 with ``size`` coefficients (sparse), for slicing.

    Returns (P, Q, R, S f, M) with P = D4, Q = -S_24 T(x) D2 + S_14 (rho + x) D1,
    R = S_04 (C^(4) coefficients of T coefficients), S f the C^(4) coefficients of
    F = 1, rho + x (size x 2, dense), M the multiplication by rho + x in the T basis.
    Every factor is banded and, but for the multiplications (built exactly on extra
    coefficients), upper triangular, and D_k maps T_j to C^(k)_(j-k) alone: the
    first n - 4 rows and n columns of these are the same sums, term by term, as the
    operators built with n coefficients (bit for bit: tested), so one build per
    (rho, beta) serves every n.
    """
    S = us.conversion_chain(0, 4, size)
    # T(x) = (rho + 1/2 + beta (1 + rho)) - rho x - x^2/2
    tension = [rho + 0.5 + beta * (1 + rho), -rho, -0.5]
    P = us.derivative(4, size).tocsr()
    Q = (-us.conversion_chain(2, 4, size) @ us.multiplication(2, size, tension) @ us.derivative(2, size)
         + us.conversion_chain(1, 4, size) @ us.multiplication(1, size, [rho, 1.0]) @ us.derivative(1, size)).tocsr()
    f = np.zeros((size, 2))
    f[:, 0] = us.chebyshev_coefficients_of_polynomial([1.0], size)
    f[:, 1] = us.chebyshev_coefficients_of_polynomial([rho, 1.0], size)
    return P, Q, S.tocsr(), S @ f, us.multiplication(0, size, [rho, 1.0])


@lru_cache(maxsize=256)
def _operators(rho: float, beta: float, n: int):
    """Spectral operators of eq. 9 for (rho, beta) with n coefficients (independent of eps, s).

    Returns (P, Q, R, rhs, g): L(s) = eps~ P + Q + c R; rhs for F = 1, rho + x; functionals
    <y>, <(rho+x) y>. Cached: spin-rate and stiffness sweeps reuse them; the ODE rows are
    sliced from one build with MAX_COEFFICIENTS per (rho, beta) (:func:`_ode_operators`).
    """
    Pn, Qn, Sn, Sf, M0 = _ode_operators(rho, beta, max(n, MAX_COEFFICIENTS))
    left, right = us.boundary_rows(n)
    # rows 0..3: v(0) = 0, v'(0) = 0, v''(1) = 0, tip condition; then the ODE's first n-4 C^(4) rows
    P = np.vstack([np.zeros((3, n)), right[3], Pn[: n - 4, :n].toarray()])
    Q = np.vstack([left[0], left[1], right[2], -beta * (1 + rho) * right[1], Qn[: n - 4, :n].toarray()])
    R = np.vstack([np.zeros((3, n)), -beta * right[0], Sn[: n - 4, :n].toarray()])
    scale = np.ones(n)
    scale[:4] = 1.0 / np.maximum(np.abs(np.vstack([left[0], left[1], right[2], right[3]])).max(axis=1), 1.0)
    P *= scale[:, None]
    Q *= scale[:, None]
    R *= scale[:, None]
    # right-hand sides for F = 1 and F = rho + x
    rhs = np.zeros((n, 2))
    rhs[3] = -beta * np.array([1.0, 1.0 + rho]) * scale[3]
    rhs[4:] = Sf[: n - 4]
    # mass-weighted functionals <y> and <(rho + x) y>
    w = us.integration_weights(n)
    g0 = (w + beta * right[0]) / (1 + beta)
    g1 = (M0[:n, :n].T @ w + beta * (1 + rho) * right[0]) / (1 + beta)
    ops = (P, Q, R, rhs, np.vstack([g0, g1]))
    for a in ops:
        a.flags.writeable = False
    return ops


@lru_cache(maxsize=64)
def radial_coefficients(mass: float, length: float, h: float, spin_rate: float) -> np.ndarray:
    """Eq. 18 (with tip mass) as a tensor: A_rad(p) = sum_kj Z_k(p) p^j C[k, j].

    The radial rod's elastic impedance is linear in the deflection integrals
    Z1..Z8 with coefficients that are polynomials of degree <= 3 in p = s/W;
    C holds those coefficients, so that rods sharing one solver (equal eps,
    rho, beta, damping) are summed once (after the azimuth rotation of
    eq. 21) and A is one matrix product per evaluation.

    Parameters
    ----------
    mass : float
        mu l + m, kg.
    length : float
        l, m.
    h : float
        Height of the root above the composite equatorial plane, m.
    spin_rate : float
        W, rad/s.

    Returns
    -------
    ndarray, float, shape (8, 4, 6, 6)
        C[k, j, row, column], rows (M1, M2, M3, K1, K2, K3), columns
        (Omega1, Omega2, Omega3~, c1, c2, c3), rod along body axis 1.
        Cached and read-only.
    """
    W, l = spin_rate, length
    W2 = W * W
    # row vectors of <v>, <(rho+x) v>, <w>, <(rho+x) w> over the six velocities, as
    # V[k, j, column] (coefficient of Z_k p^j), s = p W:
    # a_v = -[-s h O1 + W h O2 + W c1 + s c2] / (W^2 l), b_v = -s O3 / W^2,
    # a_w = -s c3 / (W^2 l), b_w = -(W O1 - s O2) / W^2
    def v_row(za, zb):
        V = np.zeros((8, 4, 6))
        V[za, 1, 0] = h / (W * l)
        V[za, 0, 1] = -h / (W * l)
        V[zb, 1, 2] = -1.0 / W
        V[za, 0, 3] = -1.0 / (W * l)
        V[za, 1, 4] = -1.0 / (W * l)
        return V

    def w_row(za, zb):
        V = np.zeros((8, 4, 6))
        V[zb, 0, 0] = -1.0 / W
        V[zb, 1, 1] = 1.0 / W
        V[za, 1, 5] = -1.0 / (W * l)
        return V

    def times(poly, V):
        """V multiplied by the polynomial sum_i poly[i] p^i (degree stays <= 3)."""
        out = np.zeros_like(V)
        for i, c in enumerate(poly):
            if c:
                out[:, i:] += c * V[:, : 4 - i]
        return out

    v0, v1 = v_row(0, 1), v_row(2, 3)
    w0, w1 = w_row(4, 5), w_row(6, 7)
    m = mass
    rows = [
        times([m * l * h * W2, 0.0, -m * l * h * W2], v0),                          # M1, eq. 13a
        times([-m * l * l * W2, 0.0, -m * l * l * W2], w1)
        + times([0.0, -2 * m * l * h * W2], v0),                                    # M2, eq. 13b
        times([0.0, 0.0, m * l * l * W2], v1),                                      # M3, eq. 13c
        times([0.0, -2 * m * l * W2], v0),                                          # K1, eq. 13d
        times([-m * l * W2, 0.0, m * l * W2], v0),                                  # K2, eq. 13e
        times([0.0, 0.0, m * l * W2], w0),                                          # K3, eq. 13f
    ]
    C = np.stack(rows, axis=-2)
    C.flags.writeable = False  # cached (equal rods, repeated models): shared, never modified
    return C


def apply_coefficients(C, Z, p) -> np.ndarray:
    """A(p) = sum_kj Z_k p^j C[k, j] for C of :func:`radial_coefficients` (possibly summed).

    Parameters
    ----------
    C : ndarray, shape (8, 4, 6, 6)
    Z : ndarray, complex, shape (..., 8)
    p : ndarray, complex, shape (...)

    Returns
    -------
    ndarray, complex, shape (..., 6, 6)
    """
    p = np.asarray(p, dtype=complex)
    Z = np.asarray(Z)
    powers = p[..., None] ** np.arange(4)
    ZP = (Z[..., :, None] * powers[..., None, :]).reshape(p.shape + (32,))
    return (ZP @ C.reshape(32, 36)).reshape(p.shape + (6, 6))


def radial_impedance(Z, p, mass: float, length: float, h: float, spin_rate: float) -> np.ndarray:
    """Impedance of a radial rod along body axis 1 (Kulla eq. 18, with tip mass).

    Only the elastic part: the rod as a rigid line is part of the composite
    rigid body (A_rig). See :func:`radial_coefficients`.

    Parameters
    ----------
    Z : ndarray, shape (..., 8)
        Z1..Z8 at p (:meth:`RadialRodSolver.z_integrals`).
    p : complex or ndarray, shape (...)
        s / W.
    mass : float
        mu l + m, kg.
    length : float
        l, m.
    h : float
        Height of the root above the composite equatorial plane, m.
    spin_rate : float
        W, rad/s.

    Returns
    -------
    ndarray, complex, shape (..., 6, 6)
        Rows (M1, M2, M3, K1, K2, K3) in N m and N, columns (Omega1, Omega2,
        Omega3~, c1, c2, c3) in rad/s and m/s.
    """
    return apply_coefficients(radial_coefficients(mass, length, h, spin_rate), Z, p)
