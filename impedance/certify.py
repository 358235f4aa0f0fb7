"""Completeness certificate of a root list: zeros of det A counted by the argument principle.

A root list in the band 0 <= Im s <= W_max is complete when the number of
zeros of the entire function F(s) = D(s) prod_q Delta_q(s) (D the reduced
characteristic function of :mod:`.roots`, Delta_q a factor with a simple zero
at each decoupled rod frequency, i.e. each pole of det A, counted per rod and
plane) inside a rectangle around the band equals the listed roots (with
multiplicity) plus the decoupled modes (rod modes sitting exactly at a
decoupled frequency, which no determinant of A shows). The count is the
winding number of D along the rectangle plus the number of decoupled
frequencies inside it; no function of the search is used. Where the two
differ, the zeros the list lacks are located (subdivision of the rectangle
and secant iterations on D with the known roots and poles divided out).

Theory, choices and tests: DERIVATION.md, "Certified completeness (certify.py)".
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import NumericalError
from ..results import Root
from ..system import RADIAL
from .axial import damped_axial_poles
from .characteristic import CharacteristicFunction
from .kernels import _plain, _secant
from .poles import _axial_bending_frequencies, covering_frequencies
from .solve import RootFinder

#: relative tolerance below which a root counts as real (it and its mirror conj s are one zero)
REAL_RTOL = 1e-9
#: radius of the small circle around each pole, relative to |p| (zeros inside count as decoupled modes)
POLE_RADIUS = 1e-7
#: every rod mode with undamped frequency below this multiple of the band is a pole taken into
#: account (the rectangle's corners lie within 1.36 times the band; DERIVATION.md, "The region")
POLE_REACH = 1.45
#: refinement thresholds of the phase tracking: per sampled segment, arg and log|D| changes
_MAX_DARG = 0.6
_MAX_DLOG = 1.0


@dataclass
class Certificate:
    """Outcome of :func:`certify`.

    Counts are over the rectangle ``region`` (symmetric about the real axis,
    rad/s): a listed root with Im s > 0 stands for itself and its mirror
    conj(s), a real root for one zero.

    Attributes
    ----------
    zeros_counted : int
        Zeros of F (system modes) in the rectangle by the argument principle.
    roots_found : int
        Listed roots in the rectangle (with their mirrors) plus decoupled modes
        (after :func:`certified_solve`: plus the ``located`` zeros it added).
    certified : bool
        ``zeros_counted == roots_found``: the list is complete.
    evaluations : int
        Evaluations of det A(s) (points s).
    decoupled_modes : int
        Zeros of F at decoupled frequencies (within 1e-7 relative) not in the list.
    located : list of complex
        Zeros the list lacked, found by the search (Im >= 0, rad/s), in the band
        (after :func:`certified_solve`: the roots it added).
    above_band : list of complex
        Zeros found between the band's top max_frequency and the rectangle's
        (placed up to 2% above it, away from known roots and poles): accounted
        for, not roots of the band.
    region : tuple of float
        (Re min, Re max, Im max) of the rectangle, rad/s (Im from -Im max).
    listed_outside : int
        Listed roots outside the rectangle (e.g. overdamped, Re s < Re min): not counted.
    """

    zeros_counted: int
    roots_found: int
    certified: bool
    evaluations: int
    decoupled_modes: int = 0
    located: list = field(default_factory=list)
    region: tuple = (0.0, 0.0, 0.0)
    above_band: list = field(default_factory=list)
    listed_outside: int = 0

    def to_dict(self) -> dict:
        return {"zeros_counted": int(self.zeros_counted), "roots_found": int(self.roots_found),
                "certified": bool(self.certified), "evaluations": int(self.evaluations),
                "decoupled_modes": int(self.decoupled_modes),
                "located": [[float(z.real), float(z.imag)] for z in self.located],
                "above_band": [[float(z.real), float(z.imag)] for z in self.above_band],
                "listed_outside": int(self.listed_outside),
                "region": {"re": [float(self.region[0]), float(self.region[1])],
                           "im": [-float(self.region[2]), float(self.region[2])]},
                "counting": "rectangle symmetric about the real axis; a root with Im s > 0 counts "
                            "with its mirror conj(s)"}


class _Counter:
    """D(s) of the damped model with an evaluation counter (vectorised, complex)."""

    def __init__(self, finder):
        self.D = CharacteristicFunction(finder.damped)
        self.evaluations = 0

    def __call__(self, s):
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        self.evaluations += s.size
        with np.errstate(all="ignore"):
            return self.D(s)


class _OnContour(Exception):
    """A zero or pole lies (numerically) on the contour: move it."""


def _winding(f, nodes, closed, hmin):
    """Change of arg f along the polyline ``nodes`` / 2 pi, sampled adaptively.

    Segments are bisected until arg f changes by at most 0.6 rad and log|f|
    by at most 1 along each; then every segment is bisected once more and the
    count must not change (else refinement goes on). Returns (total phase
    change / pi, nodes, values). ``closed``: the polyline returns to its start.
    Raises _OnContour where a segment below ``hmin`` still needs refinement.
    """
    z = np.asarray(nodes, dtype=complex)
    v = f(z)
    previous = None
    for _ in range(40):
        if not np.all(np.isfinite(v)) or np.any(v == 0):
            raise _OnContour()
        zz, vv = (np.append(z, z[0]), np.append(v, v[0])) if closed else (z, v)
        ratio = vv[1:] / vv[:-1]
        darg = np.angle(ratio)
        bad = (np.abs(darg) > _MAX_DARG) | (np.abs(np.log(np.abs(ratio))) > _MAX_DLOG)
        if not bad.any():
            total = darg.sum() / np.pi
            if previous is not None and round(total) == round(previous):
                return total, z, v
            previous = total
            # the refinement check: bisect every segment once (those not already below hmin)
            bad = np.abs(zz[1:] - zz[:-1]) >= hmin
        else:
            previous = None
            if np.any(np.abs(zz[1:] - zz[:-1])[bad] < hmin):
                raise _OnContour()
        seg = np.nonzero(bad)[0]
        mid = 0.5 * (zz[seg] + zz[seg + 1])
        vm = f(mid)
        z = np.insert(z, seg + 1, mid)
        v = np.insert(v, seg + 1, vm)
    raise NumericalError("argument principle: the phase of det A along the contour did not settle "
                         f"after 40 refinements ({z.size} points)")


def _decoupled_poles(finder, limit, reach):
    """Distinct damped decoupled frequencies p (Im >= 0, |Im| <= limit) and their counts m_p.

    Every rod and plane, all modes whose undamped frequency is below ``reach``
    rad/s (not only the three :func:`decoupled_frequencies` lists: a damped
    pole has |p| ~ its undamped frequency, so ``reach`` >= the largest |s| of
    the rectangle takes in every pole inside it); equal rods give equal values.
    """
    W = finder.W
    model = finder.damped
    vals = []
    for (kind, fr, solver, _, _), undamped in zip(_rods(model), _rods(finder.undamped)):
        if kind == RADIAL:
            usolver = undamped[2]
            for plane in ("meridian", "equatorial"):
                w = W * covering_frequencies(lambda c: usolver.decoupled(plane, c), reach / W)
                for wk in w[w <= reach]:
                    vals.append(W * solver.damped_pole(wk / W, plane))
        else:
            count = 4
            while True:
                wn = _axial_bending_frequencies(fr, count)
                if wn[-1] - W > reach or count > 256:
                    break
                count *= 2
            tau = fr.rod.damping * model.damping_scale
            for w in wn[np.abs(wn - W) <= reach]:
                vals += [x for x in damped_axial_poles(w, W, tau) if x.imag >= 0]
    vals = sorted(vals, key=lambda x: (x.imag, x.real))
    poles = []
    for x in vals:
        x = complex(x.real, 0.0) if abs(x.imag) <= REAL_RTOL * abs(x) else x
        for q in poles:
            if abs(q[0] - x) <= 1e-10 * max(abs(x), W):
                q[1] += 1
                break
        else:
            poles.append([x, 1])
    return [(p, m) for p, m in poles if abs(p.imag) <= limit]


def _rods(model):
    """The model's rods as (kind, frame, solver, mass, T) records."""
    return getattr(model, "rods", None) or model._rods


def _as_complex(roots):
    out = []
    for r in roots:
        s = complex(r.s if isinstance(r, Root) else r)
        out.append(complex(s.real, abs(s.imag)))
    return out


def _mult(s):
    """Zeros in the symmetric rectangle one listed root (Im >= 0) stands for."""
    return 1 if abs(s.imag) <= REAL_RTOL * max(abs(s), 1e-300) else 2


class _Region:
    """The rectangle [-a, b] x [-H, H] (rad/s) around the band, edges placed away from known points."""

    def __init__(self, finder, wmax, known, poles):
        W = finder.W
        # 0.6 W_max either side of the imaginary axis (growth rates of unstable roots are below
        # the rigid nutation's modulus, W_max >= 2 |rigid nutation| by default), widened to take
        # in the listed roots (up to 0.9 W_max), left of -1/(2 tau) never (accumulation point)
        taus = [r.damping for r in finder.system.rods if r.damping > 0]
        re = np.array([s.real for s in known] + [0.0])
        a = min(0.9 * wmax, max(0.6 * wmax, -1.2 * re.min()))
        self.a = a if not taus else min(a, 0.45 / max(taus))
        self.b = min(0.9 * wmax, max(0.6 * wmax, 1.2 * re.max()))
        pts = np.array(list(known) + [p for p, _ in poles], dtype=complex)
        # the top edge in [W_max, 1.02 W_max]: the lowest place at least 1e-3 W_max (or half the
        # largest distance available) from every known root and pole (the lower, the fewer zeros
        # above the band it takes in, each of which costs a search)
        cand = wmax * (1 + np.linspace(5e-4, 0.02, 40))
        if pts.size:
            d = np.min(np.abs(cand[:, None] - np.abs(pts.imag)[None, :]), axis=1)
            self.H = float(cand[np.argmax(d >= min(1e-3 * wmax, 0.5 * d.max()))])
        else:
            self.H = float(cand[0])
        self.W = W
        self.pts = pts

    def shift(self, k):
        """Move every edge a little (k-th attempt) after a zero was found on the contour."""
        f = 1 + 0.0037 * k
        self.a *= f
        self.b *= 1 / f
        self.H *= 1 + 0.0011 * k

    def upper_path(self):
        """Nodes from b up to b + jH, across to -a + jH, down to -a (initial sampling)."""
        a, b, H = self.a, self.b, self.H
        right = b + 1j * np.linspace(0, H, 17)
        xs = list(np.linspace(b, -a, 41))
        for p in self.pts:
            d = abs(H - abs(p.imag))
            if d < 0.25 * H and -a < p.real < b:
                xs += list(p.real + d * np.array([-4, -2, -1, -0.5, 0, 0.5, 1, 2, 4]))
        xs = np.array(sorted({float(x) for x in xs if -a < x < b}, reverse=True))
        xs = xs[np.concatenate([[True], np.abs(np.diff(xs)) > 1e-6 * (a + b)])]
        top = xs + 1j * H
        left = -a + 1j * np.linspace(H, 0, 17)
        return np.concatenate([right, top, left])

    def inside(self, s):
        return -self.a < s.real < self.b and abs(s.imag) < self.H


def _count(D, region):
    """Winding of D along the symmetric rectangle (an integer), via the upper half and D(conj s) = conj D(s)."""
    for k in range(1, 6):
        try:
            total, _, _ = _winding(D, region.upper_path(), False, 1e-9 * region.H)
        except _OnContour:
            region.shift(k)
            continue
        n = int(round(total))
        if abs(total - n) > 0.05:
            raise NumericalError(f"argument principle: the winding of det A is not an integer ({total:.4f})")
        return n
    raise NumericalError("argument principle: a zero or pole of det A stays on the counting contour")


def _circle(c, r, m=24):
    return c + r * np.exp(2j * np.pi * np.arange(m) / m)


def certify(system, roots, max_frequency, finder=None, locate=True) -> Certificate:
    """Check that ``roots`` are all the natural frequencies of ``system`` in the band.

    Parameters
    ----------
    system : System
    roots : iterable of Root or complex
        Roots with Im s >= 0 (rad/s, body frame), as :func:`natural_frequencies`
        lists them (the conjugates are implied); decoupled modes (rod modes at a
        decoupled frequency) are not to be listed.
    max_frequency : float
        Upper end of the band 0 <= Im s <= max_frequency, rad/s.
    finder : RootFinder, optional
        Reused (its models and damped poles) when given.
    locate : bool
        Search for the zeros the list lacks (subdivision and secant iterations).

    Returns
    -------
    Certificate
        Never raises for an incomplete list: ``certified`` is False and
        ``located`` holds the missing zeros that were found.
    """
    finder = finder or RootFinder(system, max_frequency)
    wmax = float(max_frequency)
    D = _Counter(finder)
    listed = _as_complex(roots)
    poles = _decoupled_poles(finder, 1.05 * wmax, POLE_REACH * wmax)
    region = _Region(finder, wmax, listed, poles)
    N_D = _count(D, region)
    # the poles in the rectangle: winding of D on a small circle around each (its local order
    # with the sign of a zero; zeros within that circle belong to the pole's decoupled modes)
    inner = [(p, m) for p, m in poles if region.inside(p)]
    P = sum(m * _mult(p) for p, m in inner)
    N = N_D + P
    w_p = []
    if inner:  # (all circles in one evaluation)
        v = D(np.concatenate([_circle(p, POLE_RADIUS * max(abs(p), 1e-3 * region.W)) for p, _ in inner]))
        for vp in v.reshape(len(inner), -1):
            w_p.append(int(round(np.angle(np.roll(vp, -1) / vp).sum() / (2 * np.pi))))
    def in_disk(s, p):
        return abs(s - p) <= POLE_RADIUS * max(abs(p), 1e-3 * region.W)

    near = [any(in_disk(s, p) for p, _ in inner) for s in listed]
    in_box = [s for s, nr in zip(listed, near) if region.inside(s) and not nr]
    # each pole's disk holds w_p + m_p zeros of F (and its mirror as many): the listed roots
    # there and the decoupled modes
    at_poles = sum((w + m) * _mult(p) for (p, m), w in zip(inner, w_p))
    decoupled = at_poles - sum(_mult(s) for s, nr in zip(listed, near) if nr)
    M = sum(_mult(s) for s in in_box) + at_poles
    located, above = [], []
    if locate and N > M:
        for s in _locate(D, region, inner, w_p, in_box, N - M):
            if not finder.damped_any and abs(s.real) <= 1e-12 * abs(s):
                s = complex(0.0, s.imag)  # undamped: on the imaginary axis (round-off off it)
            (located if s.imag <= wmax * (1 + 1e-12) else above).append(s)
    return Certificate(zeros_counted=N, roots_found=M, certified=(N == M), evaluations=D.evaluations,
                       decoupled_modes=decoupled, located=located, region=(-region.a, region.b, region.H),
                       above_band=above, listed_outside=sum(not region.inside(s) for s in listed))


def _deflated(D, region, inner, w_p, known):
    """G(s) = D(s) prod (s - p)^-w_p / prod (s - r): D with the known poles and roots divided out."""
    H = region.H
    fac_p = [(p, w) for (p, _), w in zip(inner, w_p) if w != 0]
    fac_p += [(p.conjugate(), w) for p, w in fac_p if _mult(p) == 2]
    zs = list(known) + [s.conjugate() for s in known if _mult(s) == 2]

    def G(s):
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        v = D(s)
        for p, w in fac_p:
            v = v * ((s - p) / H) ** (-w)
        for r in zs:
            v = v / ((s - r) / H)
        return v
    return G


def _rect_count(G, lo, hi, hmin):
    """Zeros of G in the rectangle with corners lo, hi (closed contour, adaptive); and its samples."""
    x0, y0, x1, y1 = lo.real, lo.imag, hi.real, hi.imag
    n = 9
    t = np.linspace(0, 1, n)[:-1]
    nodes = np.concatenate([x0 + (x1 - x0) * t + 1j * y0, x1 + 1j * (y0 + (y1 - y0) * t),
                            x1 - (x1 - x0) * t + 1j * y1, x0 + 1j * (y1 - (y1 - y0) * t)])
    total, z, v = _winding(G, nodes, True, hmin)
    return int(round(total / 2)), z, v


def _locate(D, region, inner, w_p, known, missing):
    """Zeros of D in the rectangle that ``known`` lacks (``missing`` of them counted), Im >= 0.

    Kravanja-Van Barel style: a piece of the rectangle's upper half (bottom
    edge slightly below the real axis) that holds zeros of the deflated
    function G (counted on its boundary) is first tried by secant iterations
    on G from the boundary sample of smallest |G| (a zero close to an edge)
    and from its centre; a piece whose zeros are not all found so is
    quartered, down to 1/64 of the band. Each zero found is polished on D
    and divided out of G before the next count.
    """
    found = []
    H = region.H
    hmin = 1e-9 * H

    def new_zero(s):
        return region.inside(complex(s.real, abs(s.imag))) and all(
            abs(complex(s.real, abs(s.imag)) - f) > 1e-9 * abs(f) for f in found)

    todo = [(complex(-region.a, -1e-3 * H), complex(region.b, H), 0)]
    for _ in range(400):
        if not todo or sum(_mult(s) for s in found) >= missing:
            break
        lo, hi, depth = todo.pop()
        G = _deflated(D, region, inner, w_p, list(known) + found)
        try:
            c, z, v = _rect_count(G, lo, hi, hmin)
        except _OnContour:
            # move the cut: the same piece slightly enlarged
            d = 0.0123 * (hi - lo)
            todo.append((lo - d, hi + d.real + 1j * d.imag, depth + 1))
            continue
        if c <= 0:
            continue
        size = max((hi - lo).real, (hi - lo).imag)
        got, inside = 0, 0
        for seed in (z[np.argmin(np.abs(v))], 0.5 * (lo + hi)):
            if got >= c:
                break
            G = _deflated(D, region, inner, w_p, list(known) + found)
            s, ok = _secant(_plain(G), seed, seed + 1e-3 * size * (1 + 1j), tol=1e-13)
            if not ok or not np.isfinite(s) or not new_zero(s):
                continue
            # polish on D itself (the division by near roots only conditioned the start)
            s2, ok2 = _secant(_plain(D), s, s * (1 + 1e-8), tol=1e-14)
            if ok2 and abs(s2 - s) <= 1e-6 * abs(s):
                s = s2
            s = complex(s.real, abs(s.imag))
            if abs(s.imag) <= REAL_RTOL * abs(s):
                s = complex(s.real, 0.0)
            found.append(s)
            got += 1
            inside += lo.real <= s.real <= hi.real and lo.imag <= s.imag <= hi.imag
        if inside >= c:
            continue
        if got:
            todo.append((lo, hi, depth))  # counted again with the new zeros divided out
            continue
        if size < H / 64 or depth > 8:
            continue
        # quarter at off-centre cuts (centre lines would run along the axes, where roots sit)
        xm = lo.real + 0.4817 * (hi - lo).real
        ym = lo.imag + 0.5137 * (hi - lo).imag
        todo += [(complex(lo.real, lo.imag), complex(xm, ym), depth + 1),
                 (complex(xm, lo.imag), complex(hi.real, ym), depth + 1),
                 (complex(lo.real, ym), complex(xm, hi.imag), depth + 1),
                 (complex(xm, ym), complex(hi.real, hi.imag), depth + 1)]
    return [s for s in found if region.inside(s)]


def certified_solve(finder, result):
    """The hook of a full solve: certify ``result`` (FrequencyResult), add located roots, or raise.

    Sets ``result.certificate`` (dict) and ``finder.certificate`` (Certificate).
    Located zeros with Im s <= max_frequency are appended to ``result.roots``
    (kind "rod"), not to ``finder.found`` (the roots a sweep continues: the
    tracker follows one root of a real pair, see DERIVATION.md); a list that still cannot be
    reconciled raises NumericalError (exit 3) naming the counts and what is missing.
    """
    cert = certify(finder.system, result.roots, result.max_frequency, finder=finder)
    if cert.located or cert.above_band:
        total = cert.roots_found + sum(_mult(s) for s in cert.located + cert.above_band)
        cert = Certificate(cert.zeros_counted, total, cert.zeros_counted == total, cert.evaluations,
                           cert.decoupled_modes, cert.located, cert.region, cert.above_band, cert.listed_outside)
        add = list(cert.located)
        result.roots = sorted(result.roots + [Root(s, "rod") for s in add], key=lambda r: (r.s.imag, r.s.real))
        if add and hasattr(finder, "renamed_with"):
            # the nutation rule needs every root: one of the located ones may carry the name
            result = finder.renamed_with(result, add)
    finder.certificate = cert
    result.certificate = cert.to_dict()
    if not cert.certified:
        diff = cert.zeros_counted - cert.roots_found
        what = (f"{diff} zero(s) of det A not located" if diff > 0 else
                f"{-diff} listed root(s) more than zeros counted (spurious or duplicate roots)")
        raise NumericalError(
            f"root list not certified complete: {cert.zeros_counted} zeros counted by the argument principle in "
            f"Re s in [{cert.region[0]:.4g}, {cert.region[1]:.4g}], |Im s| <= {cert.region[2]:.6g} rad/s, "
            f"{cert.roots_found} accounted for (listed roots with their mirrors, {cert.decoupled_modes} decoupled "
            f"modes, located {[complex(round(z.real, 6), round(z.imag, 6)) for z in cert.located]}): {what}")
    return result


@dataclass
class WindowCertificate:
    """Outcome of :func:`certify_window`: the zeros of one block's D in a frequency window.

    Attributes
    ----------
    zeros_counted : int
        Zeros of the block's D in the rectangle (argument principle, poles'
        windings added: zeros of D there, wherever they sit).
    roots_found : int
        Listed roots in the rectangle outside the poles' disks plus the net
        windings of D on those disks.
    certified : bool
        ``zeros_counted == roots_found``.
    evaluations : int
        Evaluations of det A(s) (points s).
    window : tuple of float
        (lo, hi), rad/s: the rectangle is -a <= Re s <= a, lo <= Im s <= hi with a = (hi - lo) / 2.
    """

    zeros_counted: int
    roots_found: int
    certified: bool
    evaluations: int
    window: tuple = (0.0, 0.0)


def certify_window(finder, block_index, lo, hi, roots) -> WindowCertificate:
    """Check that ``roots`` are all the zeros of one block's undamped D with lo <= Im s <= hi.

    DERIVATION.md, "Root finding (solve.py, tracking.py)": window solves. The
    winding of D (block ``block_index`` of ``finder.blocks``, undamped model)
    along the rectangle [-a, a] x [lo, hi] (a = (hi - lo) / 2; lo > 0, so the
    origin and the mirror images -j omega lie outside) is the number of its
    zeros minus its poles there; each pole j omega_p inside (a decoupled
    frequency) contributes its net winding on a circle of radius 1e-7 omega_p
    (its order with the sign of a zero, plus zeros within the circle). The
    list is complete when the winding equals the listed roots outside those
    circles plus the circles' windings. Nothing of the search is used.

    Parameters
    ----------
    finder : RootFinder
        Of the system (undamped: every retardation time 0).
    block_index : int
    lo, hi : float
        Window, rad/s, 0 < lo < hi; its edges must not hold a root or a pole.
    roots : iterable of complex
        The block's roots in the window (Im > 0).

    Returns
    -------
    WindowCertificate
        ``certified`` False when the counts differ or the contour could not be
        resolved (a zero or pole on it).
    """
    D = CharacteristicFunction(finder.undamped, block=finder.blocks[block_index])
    calls = [0]

    def f(s):
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        calls[0] += s.size
        with np.errstate(all="ignore"):
            return D(s)

    a = 0.5 * (hi - lo)
    poles = np.unique(np.round(finder._pole_array, 12))
    poles = poles[(poles > lo) & (poles < hi)]
    listed = [complex(r) for r in roots]
    try:
        n, _, _ = _rect_count(f, complex(-a, lo), complex(a, hi), 1e-9 * hi)
    except (_OnContour, NumericalError):
        return WindowCertificate(0, len(listed), False, calls[0], (lo, hi))
    w_p = 0
    radius = POLE_RADIUS * poles
    if poles.size:
        v = f(np.concatenate([_circle(1j * p, r) for p, r in zip(poles, radius)]))
        for vp in v.reshape(poles.size, -1):
            w_p += int(round(np.angle(np.roll(vp, -1) / vp).sum() / (2 * np.pi)))
    outside = sum(1 for s in listed if not np.any(np.abs(s - 1j * poles) <= radius))
    found = outside + w_p
    return WindowCertificate(n, found, n == found, calls[0], (lo, hi))
