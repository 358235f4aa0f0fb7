"""Independent quasi-static margin matrix K (impedance/DERIVATION.md, "Reference results and checks"), for cross-checking the impedance code.

The spin vector W (t1, t2, 1) is held fixed in the body; every rod is solved
as a static beam in that centrifugal field with scipy's collocation BVP solver
(no Chebyshev, no impedance matrices, no eq. 18 or eq. 21), the centre of mass
shift of the deflected system is found for free translation, and K follows
from the first-order change of (J13, J23):

    K = [[I3 - I1, -I12], [-I12, I3 - I2]] + R/W - dI,  dI t = (dJ13, dJ23).

Geometry is handled with plain 3-vectors in body axes.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import quad, solve_bvp

TOL = 1e-10


def _static_beam(EI, tension, load, tip_load, tip_spring, length, spring_density=0.0):
    """Solve EI y'''' - (T y')' - k y = load(s) on [0, l], clamped at 0.

    Tip: y''(l) = 0, EI y'''(l) - T(l) y'(l) - tip_spring y(l) = -tip_load.
    ``spring_density`` k is the (destabilising) centrifugal term mu W^2.
    Returns a callable y(s).
    """
    def rhs(s, Y):
        y, y1, y2, y3 = Y
        T, dT = tension(s)
        # EI y'''' = load + (T y')' + k y = load + T y'' + T' y' + k y
        return np.vstack([y1, y2, y3, (load(s) + T * y2 + dT * y1 + spring_density * y) / EI])

    def bc(Ya, Yb):
        T_l, _ = tension(length)
        return np.array([Ya[0], Ya[1], Yb[2], EI * Yb[3] - T_l * Yb[1] - tip_spring * Yb[0] + tip_load])

    s = np.linspace(0.0, length, 401)
    sol = solve_bvp(rhs, bc, s, np.zeros((4, s.size)), tol=TOL, max_nodes=200000)
    if not sol.success:
        raise RuntimeError(sol.message)
    return lambda x: sol.sol(x)[0]


def _moment(mu, m, length, f):
    """int_0^l mu f(s) ds + m f(l)."""
    return quad(lambda s: mu * f(s), 0.0, length, epsabs=0, epsrel=1e-12, limit=200)[0] + m * f(length)


def quasistatic_margin_matrix(system) -> np.ndarray:
    W = system.spin_rate
    W2 = W * W
    mp = system.mass_properties
    J = mp.inertia
    e3 = np.array([0.0, 0.0, 1.0])
    # per rod: responses to unit loads (per mu W^2 for distributed, consistently at the tip)
    pieces = []
    for fr in system.rod_frames:
        rod = fr.rod
        mu, EI, l, m = rod.mass_per_length, rod.bending_stiffness, rod.length, rod.tip_mass
        e = fr.direction
        if rod.kind == "radial":
            r = fr.r

            def tension(s, r=r, mu=mu, l=l, m=m):
                return (mu * W2 * (r * (l - s) + 0.5 * (l * l - s * s)) + m * W2 * (r + l),
                        -mu * W2 * (r + s))

            # in-plane: EI v'''' - (T v')' - mu W^2 v = mu W^2 q (q uniform),
            # tip: EI v''' - T v' + m W^2 v = -m W^2 q
            v_u = _static_beam(EI, tension, lambda s: mu * W2 + 0 * s, m * W2, -m * W2, l, mu * W2)
            # meridian: EI w'''' - (T w')' = mu W^2 (r + s) g, tip m W^2 (r + l) g
            w_r = _static_beam(EI, tension, lambda s: mu * W2 * (r + s), m * W2 * (r + l), 0.0, l)
            pieces.append(("radial", fr, v_u, w_r))
        else:
            z0, sg = fr.root_position[2], fr.sign

            def none(s):
                return (0.0 * s, 0.0 * s)

            y_u = _static_beam(EI, none, lambda s: mu * W2 + 0 * s, m * W2, -m * W2, l, mu * W2)
            y_z = _static_beam(EI, none, lambda s: mu * W2 * (z0 + sg * s), m * W2 * (z0 + sg * l),
                               -m * W2, l, mu * W2)
            pieces.append(("axial", fr, y_u, y_z))

    def deflection_moments(t, c):
        """Sum m delta (3-vector) and (dJ13, dJ23) for tilt t and centre shift c (first order)."""
        first = np.zeros(3)
        dJ = np.zeros(2)
        for kind, fr, ya, yb in pieces:
            rod = fr.rod
            mu, l, m = rod.mass_per_length, rod.length, rod.tip_mass
            e = fr.direction
            if kind == "radial":
                n = np.cross(e3, e)
                # in-plane load per mu W^2: v - c.n - h t.n   -> v = q v_u with q = -(c.n + h t.n)
                q = -(c @ n + fr.h * (t @ n))
                # meridian load per mu W^2: -(r + s) (t . e)  -> w = g w_r with g = -(t . e)
                g = -(t @ e)
                Mv = q * _moment(mu, m, l, ya)
                Mw = g * _moment(mu, m, l, yb)
                first += Mv * n + Mw * e3
                # dJ13 = -sum m ((r+s) e_x w + h n_x v), dJ23 likewise with y
                Mrw = g * _moment(mu, m, l, lambda s: (fr.r + s) * yb(s))
                dJ -= Mrw * e[:2] + fr.h * Mv * n[:2]
            else:
                # load per mu W^2 on each transverse component k: delta_k - c_k - z t_k
                for k in range(2):
                    d_k = lambda s, k=k: -c[k] * ya(s) - t[k] * yb(s)
                    first[k] += _moment(mu, m, l, d_k)
                    z = lambda s: fr.root_position[2] + fr.sign * s
                    dJ[k] -= _moment(mu, m, l, lambda s, d_k=d_k: z(s) * d_k(s))
        return first, dJ

    dI = np.zeros((2, 2))
    for j in range(2):
        t = np.zeros(3)
        t[j] = 1.0
        c = np.zeros(3)
        if system.translation == "free":
            # M c = sum m delta(t, c): linear in c (in-plane components only matter)
            base, _ = deflection_moments(t, c)
            G = np.zeros((2, 2))
            for k in range(2):
                ck = np.zeros(3)
                ck[k] = 1.0
                G[:, k] = deflection_moments(0 * t, ck)[0][:2]
            c[:2] = np.linalg.solve(mp.mass * np.eye(2) - G, base[:2])
        dI[:, j] = deflection_moments(t, c)[1]
    K = np.array([[J[2, 2] - J[0, 0], -J[0, 1]], [-J[0, 1], J[2, 2] - J[1, 1]]])
    return K + system.rotor_momentum / W * np.eye(2) - dI
