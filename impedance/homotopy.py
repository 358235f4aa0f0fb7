"""The nutation below the stability limit as a branch of the elastic-scale pencil.

DERIVATION.md, "The nutation below the limit: the homotopy as a pencil branch".

The nutation below the limit is, by definition, the root of the undamped
det A continued from the rigid composite's nutation as the rods' elastic parts
are switched on, A_g(s) = A_r(s) + g E(s) for g = 0 -> 1 (A_r the rigid
composite, hub and rotors; E the rods' elastic impedance; poles fixed). A is
affine in g, so one evaluation of A at s gives every g for which s is a root:
the generalised eigenvalues of the pencil (A_r(s), -E(s)) on the nutation's
block. On the frequency axis s = j omega these are the eigenvalues of a real
pencil (real or conjugate pairs), and while the homotopy's root stays on the
axis its path is the graph of one real eigenvalue branch g = phi(omega), from
phi(omega_rigid) = 0 to phi(omega*) = 1, monotone in between (a turning
point would be two roots meeting, where the path leaves the axis). Finding
omega* is then a scalar root problem on a smooth function, solved by Newton's
first step (the slope at omega_rigid by first-order perturbation) and inverse
interpolation, each one evaluation of A, instead of a continuation in g with a
root solve per step.

The branch is followed between neighbouring samples (in omega) only where it
is unambiguous: it moves by at most a quarter of its distance to every other
eigenvalue at both samples, and no other real eigenvalue passes it (the count
of real eigenvalues below it is the same at both). Where that fails the step
is halved; where the march cannot go on, or the branch is not real,
:func:`nutation_branch` returns None and the caller continues in g as before
(``RootFinder.nutation_root``).

Damped (every root of the damped craft continued from the undamped one, as
``RootFinder.continue_in_damping``): the damped pencil's branch at the
undamped sample next to the root, the eigenvalue nearest the undamped one
(accepted where the damping moved it by at most a quarter of its distance to
the other eigenvalues), followed by complex secant steps on phi_d(s) - 1.
"""

from __future__ import annotations

import cmath
import math

import numpy as np
from scipy.linalg import lapack

from ..branch import MAX_EVALUATIONS, _march, _others, _pick, _sample


class ElasticPencil:
    """(A_r(s), A_r(s) - A(s)) on one block of the active dofs: A_r x = g (A_r - A) x <=> A_g(s) x = 0.

    ``model``: an ImpedanceModel (undamped or damped); ``block``: dof numbers
    (a block of A that decouples from the rest). ``evaluations`` counts the
    evaluations of A (the rigid part costs nothing).
    """

    def __init__(self, model, block):
        self.model = model
        dofs = list(model.dofs)
        self.pos = np.array([dofs.index(d) for d in block])
        self._ix = np.ix_(self.pos, self.pos)
        self.evaluations = 0
        self._cache = {}

    def matrices(self, s):
        """(A_r, A) on the block at one complex s (rad/s), shapes (n, n) (the last few kept)."""
        s = complex(s)
        if s not in self._cache:
            self.evaluations += 1
            A = self.model.active(s)
            self.prefill_block(s, self._first(s), A)
        return self._cache[s]

    def evaluate(self, points):
        """Evaluate A at several points in one call (cheaper than one call each) and keep them."""
        pts = [complex(z) for z in points if complex(z) not in self._cache]
        if not pts:
            return
        full = self.model.active(np.array(pts))
        first = self._first(np.array(pts))
        self.evaluations += 1
        for k, (z, a) in enumerate(zip(pts, full)):
            self.prefill_block(z, None if first is None else first[k], a)

    def _first(self, s):
        """The pencil's first matrix at s (scalar or 1-d) on all active dofs: A_r (the rigid composite)."""
        return self.model.active(s, 0.0)

    def prefill_block(self, s, Ar, A):
        """Keep A_r and A at s, given on all active dofs (from a batch evaluated here or by the caller)."""
        if len(self._cache) > 16:
            self._cache.pop(next(iter(self._cache)))
        self._cache[complex(s)] = (np.asarray(Ar)[self._ix], np.asarray(A)[self._ix])

    def _ggev(self, s):
        """(finite eigenvalues, right eigenvectors or None) at s, kept with the matrices."""
        key = (complex(s), "ggev")
        if key in self._cache:
            return self._cache[key]
        Ar, A = self.matrices(s)
        N = Ar - A
        if Ar.shape == (2, 2):
            out = _pencil_2x2(Ar, N)
        else:
            # LAPACK's generalised eigenproblem directly (scipy.linalg.eig's checks cost 20x
            # the solve of a small pencil); g = alpha / beta, beta = 0 an infinite eigenvalue.
            # The vectors are computed with the values (they are often wanted)
            alpha, beta, _, vr, _, info = lapack.zggev(Ar, N, compute_vl=0, compute_vr=1)
            if info != 0:
                out = (np.zeros(0, complex), None)
            else:
                ok = np.abs(beta) > 1e-14 * np.abs(alpha)
                out = (alpha[ok] / beta[ok], vr[:, ok])
        self._cache[key] = out
        return out

    def eigenvalues(self, s):
        """The finite elastic scales g at which s is a root of det A_g on the block (1-d complex)."""
        return self._ggev(s)[0]

    def vector(self, s, g_near):
        """(g, right eigenvector) of the eigenvalue nearest ``g_near``; the vector on all active dofs."""
        g, vr = self._ggev(s)
        if not g.size:
            return np.nan, None
        k = int(np.argmin(np.abs(g - g_near)))
        v = np.zeros(len(self.model.dofs), dtype=complex)
        v[self.pos] = vr[:, k]
        return complex(g[k]), v

    def rigid_slope(self, s0):
        """d phi / ds (1/(rad/s)) at a root s0 of the rigid block (phi = 0): -(y^H A_r' x)/(y^H E x).

        First-order perturbation of the pencil's eigenvalue at g = 0, x and y
        the right and left null vectors of A_r(s0) (A_r' = A1, constant).
        None if s0 is not a simple root of the rigid block.
        """
        Ar, A = self.matrices(s0)
        u, sv, vh = np.linalg.svd(Ar)
        if sv[-1] > 1e-9 * sv[0] or (sv.size > 1 and sv[-2] <= 1e-6 * sv[0]):
            return None  # not a simple root of the rigid block
        x, y = vh[-1].conj(), u[:, -1]
        block_dofs = np.array(self.model.dofs)[self.pos]
        A1 = self.model._A1[np.ix_(block_dofs, block_dofs)]
        den = y.conj() @ (A - Ar) @ x
        if not np.isfinite(den) or den == 0:
            return None
        return complex(-(y.conj() @ A1 @ x) / den)


def _pencil_2x2(Ar, N):
    """Finite eigenvalues g of det(Ar - g N) = 0 for 2 x 2 matrices, and unit right eigenvectors.

    The quadratic det N g^2 - t g + det Ar = 0, t = a11 n22 + a22 n11 - a12 n21 - a21 n12,
    solved without cancellation (q = -(b + sign b sqrt(b^2 - 4 a c)) / 2, roots q/a, c/q);
    a root of modulus 1e14 or more is the infinite eigenvalue of a singular N and dropped,
    as :meth:`ElasticPencil._ggev` drops LAPACK's |beta| <= 1e-14 |alpha|. Vectors: the null
    vector of Ar - g N from its larger row.
    (A 2 x 2 call of LAPACK's zggev costs ~25 us of interface; this, ~5 us.)
    """
    # on Python complex numbers (numpy's scalar arithmetic costs ~10x more for these few operations)
    (a00, a01), (a10, a11) = np.asarray(Ar).tolist()
    (n00, n01), (n10, n11) = np.asarray(N).tolist()
    a = n00 * n11 - n01 * n10
    b = -(a00 * n11 + a11 * n00 - a01 * n10 - a10 * n01)
    c = a00 * a11 - a01 * a10
    r = cmath.sqrt(b * b - 4 * a * c)
    q = -0.5 * (b + r if (b.conjugate() * r).real >= 0 else b - r)
    if q != 0:
        roots = [c / q] + ([q / a] if a != 0 else [])
    else:  # b = 0 and a c = 0: det = a g^2 (g = 0 twice) or c (no finite root)
        roots = [0j, 0j] if a != 0 and c == 0 else []
    # LAPACK's |beta| <= 1e-14 |alpha| (an infinite eigenvalue of a singular N) as |g| >= 1e14
    roots = [x for x in roots if abs(x) < 1e14]
    g = np.array(roots, dtype=complex)
    vr = np.empty((2, g.size), dtype=complex)
    for k, x in enumerate(roots):
        m00, m01, m10, m11 = a00 - x * n00, a01 - x * n01, a10 - x * n10, a11 - x * n11
        v = (-m01, m00) if abs(m00) + abs(m01) >= abs(m10) + abs(m11) else (m11, -m10)
        nv = math.sqrt(abs(v[0]) ** 2 + abs(v[1]) ** 2)
        vr[:, k] = (v[0] / nv, v[1] / nv) if nv > 0 else (1.0, 0.0)
    return g, vr


def nutation_branch(pencil: ElasticPencil, w0: float, tol: float = 1e-13):
    """omega* (rad/s) with phi(omega*) = 1 on the real branch through (w0, 0), or None.

    ``pencil`` on the undamped model; ``w0`` the rigid composite's nutation
    frequency (> 0, body frame). Returns (omega*, samples) or None where the
    branch cannot be followed unambiguously (see the module docstring).

    March: from the sample with the largest phi < 1 (the front) towards the
    level min(1, phi_front + step) (step 1 at first: straight for the root),
    omega predicted by inverse interpolation; a sample that does not link to
    the front (``spinstab.branch._links``) or does not advance is discarded and the step
    halved (doubled again after a success). Once a sample passes phi = 1 the
    bracket is refined by inverse interpolation, every new sample linked to
    both ends of its bracket, to ``tol`` (relative, in omega).
    """
    slope = pencil.rigid_slope(1j * w0)
    if slope is None:
        return None
    dphi = (1j * slope)  # d phi / d omega = j d phi / ds
    if not np.isfinite(dphi) or abs(dphi.imag) > 1e-6 * abs(dphi) or dphi.real == 0:
        return None
    dphi = dphi.real
    ev0 = pencil.eigenvalues(1j * w0)
    k0 = _pick(ev0, 0.0)
    if abs(ev0[k0]) > 1e-8:
        return None
    samples = [_sample(w0, ev0, k0)]
    samples[0]["g"] = 0.0 + 0j  # (exactly, by construction)
    return _march(pencil, samples, w0, dphi, tol)


class CriticalPencil(ElasticPencil):
    """(A_c(s), A_c(s) - A(s)) on a block, A_c the craft with its composite I3 shifted by ``delta``.

    A is affine in I3 (dA/dI3 = D: W at (Omega1, Omega2), -W at (Omega2, Omega1), s at
    (Omega3, Omega3)), so A_c = A + delta D and A_c x = g (A_c - A) x <=> (A + (1 - g) delta D) x
    = 0: g = 1 is the craft itself, g = 0 the craft at I3 + delta. With delta the shift that makes
    K singular (the stability limit), the nutation is the root at g = 1 on the branch that leaves
    g = 0 at s = 0 (DERIVATION.md, "The nutation below the limit: from the critical hub inertia").
    """

    #: the branch followed stays in (0, 1) (:func:`_sample`)
    positive_branch = True

    def __init__(self, model, block, delta):
        super().__init__(model, block)
        self.delta = float(delta)
        idx = {d: k for k, d in enumerate(np.array(model.dofs)[self.pos])}
        W = model.system.spin_rate
        # D's constant part (the gyroscopic entries) and the block position of Omega3 (or None)
        self._d0 = np.zeros((len(self.pos),) * 2, dtype=complex)
        if 0 in idx and 1 in idx:
            self._d0[idx[0], idx[1]], self._d0[idx[1], idx[0]] = W, -W
        self._o3 = idx.get(2)

    def unit_shift(self, s):
        """D(s) = dA/dI3 on the block (rad/s)."""
        D = self._d0.copy()
        if self._o3 is not None:
            D[self._o3, self._o3] = complex(s)
        return D

    def _first(self, s):
        return None  # A_c is built from A (prefill_block)

    def prefill_block(self, s, Ar, A):
        if len(self._cache) > 16:
            self._cache.pop(next(iter(self._cache)))
        Ab = np.asarray(A)[self._ix]
        self._cache[complex(s)] = (Ab + self.delta * self.unit_shift(s), Ab)


def _linked(pencil, z, last):
    """The eigenvalue at z nearest ``last`` if it moved by at most a quarter of its distance to the others, else None."""
    ev = pencil.eigenvalues(z)
    if not ev.size:
        return None
    k = _pick(ev, last)
    o = _others(ev, k)
    if o.size and abs(ev[k] - last) > 0.25 * np.min(np.abs(o - ev[k])):
        return None
    return ev[k]


def damped_branch(pencil_d: ElasticPencil, anchor: dict, tol: float = 1e-13):
    """The damped root continued from the undamped branch, or None.

    ``anchor``: a sample of the undamped branch next to its root (dict with
    ``w``, ``g``, ``ev``, ``k`` as in :func:`nutation_branch`'s samples);
    at the anchor's s the damped pencil's eigenvalue nearest the undamped one is
    the continued branch when the damping moved it by at most a quarter of its
    distance to the other eigenvalues (damped and undamped); from there secant
    steps on phi_d(s) - 1 (the first from the anchor and a point 1e-6 |s|
    beside it, evaluated together), each iterate's branch linked to the last
    one by the same rule. Returns (s, eigenvector on
    the active dofs) with s the damped root (rad/s, complex), or None.
    """
    s_a = 1j * anchor["w"]
    # the anchor and a point 1e-6 |s| beside it in one evaluation: the first secant step
    # then has the damped slope (to ~1e-6), not the undamped one (off by ~ the damping)
    h = 1e-6 * abs(s_a)
    pencil_d.evaluate([s_a, s_a + h])
    ev = pencil_d.eigenvalues(s_a)
    if not ev.size:
        return None
    k = _pick(ev, anchor["g"])
    g = ev[k]
    o = np.concatenate([_others(ev, k) - g, _others(anchor["ev"], anchor["k"]) - anchor["g"]])
    if o.size and abs(g - anchor["g"]) > 0.25 * np.min(np.abs(o)):
        return None
    g2 = _linked(pencil_d, s_a + h, g)
    if g2 is None:
        return None
    z_prev, f_prev, z, f = s_a, g - 1.0, s_a + h, g2 - 1.0
    if f == f_prev:
        return None
    z_prev, f_prev, z = z, f, z - f * (z - z_prev) / (f - f_prev)
    last = g2
    for _ in range(MAX_EVALUATIONS):
        gz = _linked(pencil_d, z, last)
        if gz is None:
            return None
        f = gz - 1.0
        last = gz
        if abs(f) <= 1e-15:
            break
        z_new = z - f * (z - z_prev) / (f - f_prev) if f != f_prev else z
        if abs(z_new - z) <= tol * abs(z):
            break
        if abs(z_new - z) <= 1e-9 * abs(z) and abs(z - z_prev) <= 1e-4 * abs(z):
            # the secant's next error ~ the product of the last two corrections / |z|:
            # below 1e-13 |z| without evaluating there (the mode's vector from z)
            _, v = pencil_d.vector(z, gz)
            return (z_new, v) if v is not None else None
        z_prev, f_prev, z = z, f, z_new
    else:
        return None
    _, v = pencil_d.vector(z, 1.0)
    return (z, v) if v is not None else None
