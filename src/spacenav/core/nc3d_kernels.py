"""Numba kernels of Hall's 3D expected-collision-number method (Nc3D).

Unit-free numeric core (float64, SI units: m, s, rad), no domain objects, no I/O.
The method itself, its inputs and its sources are described in
:mod:`spacenav.collision.nc3d`; this module holds the per-time-point work:

1. Equinoctial elements <-> Cartesian state and the Jacobian dX(t)/dE(t0) of the
   two-body motion (Vallado & Alfano 2015, AAS 15-537, eqs. 9-10; Broucke &
   Cefola 1972). The Jacobian is computed by complex-step differentiation
   (Squire & Trapp 1998, SIAM Review 40(1)): exact to rounding, no step tuning.
2. The peak-overlap point (POP) of the two position densities at a time t, found
   by fixed-point iteration, and the linearisation of each object's curvilinear
   (equinoctial-Gaussian) density about it (Hall 2021, JSR 58(3)).
3. The collision rate dNc/dt: the inward flux of the relative-state density
   through the hard-body sphere, integrated over the sphere with a given rule
   (Hall 2021; Coppola 2012a, AAS 12-247, eqs. 31, 36-39).

Element vector ``E = (n, af, ag, chi, psi, lam)``: mean motion n (rad/s),
eccentricity-vector components af, ag, node-vector components chi, psi
(prograde set, retrograde factor +1) and mean longitude lam (rad).
"""

from __future__ import annotations

import cmath
import math

import numba
import numpy as np

TWO_PI = 2.0 * math.pi
#: Beyond this Mahalanobis distance squared exp(-MD2/2) underflows to zero in float64.
MD2_CUT = 1491.0
#: Complex-step size (absolute; derivatives carry no cancellation error).
_CSTEP = 1e-20
_SQRT_PI = math.sqrt(math.pi)
_SQRT_2 = math.sqrt(2.0)
_SQRT_2PI = math.sqrt(2.0 * math.pi)
_LOG_2PI = math.log(2.0 * math.pi)

#: Status codes of :func:`encounter_rates`.
STATUS_OK = 0
STATUS_NOT_CONVERGED = 1
STATUS_UNBOUND = 2


# ----------------------------------------------------------------------------- elements

@numba.njit(cache=True)
def cartesian_to_equinoctial(r, v, mu, out):
    """Equinoctial elements of the state (r, v), Vallado & Alfano (2015) eq. 9.

    r, v: (3,) m, m/s; out: (6,) filled with (n, af, ag, chi, psi, lam), lam in
    [0, 2 pi). Returns False (out undefined) for an unbound orbit (a <= 0 or
    e >= 1) or an exactly retrograde equatorial one (singular prograde set).
    """
    rn = math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
    v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    den = 2.0 * mu - v2 * rn
    if not den > 0.0:
        return False
    a = mu * rn / den
    rdv = r[0] * v[0] + r[1] * v[1] + r[2] * v[2]
    hx = r[1] * v[2] - r[2] * v[1]
    hy = r[2] * v[0] - r[0] * v[2]
    hz = r[0] * v[1] - r[1] * v[0]
    hn = math.sqrt(hx * hx + hy * hy + hz * hz)
    if not hn > 0.0:
        return False
    wx, wy, wz = hx / hn, hy / hn, hz / hn
    if wz + 1.0 <= 1e-10:
        return False
    c1 = (v2 - mu / rn) / mu
    c2 = rdv / mu
    ex, ey, ez = c1 * r[0] - c2 * v[0], c1 * r[1] - c2 * v[1], c1 * r[2] - c2 * v[2]
    chi = wx / (1.0 + wz)
    psi = -wy / (1.0 + wz)
    chi2, psi2 = chi * chi, psi * psi
    cc = 1.0 + chi2 + psi2
    fx, fy, fz = (1.0 - chi2 + psi2) / cc, 2.0 * chi * psi / cc, -2.0 * chi / cc
    gx, gy, gz = 2.0 * chi * psi / cc, (1.0 + chi2 - psi2) / cc, 2.0 * psi / cc
    af = fx * ex + fy * ey + fz * ez
    ag = gx * ex + gy * ey + gz * ez
    if af * af + ag * ag >= 1.0:
        return False
    xx = fx * r[0] + fy * r[1] + fz * r[2]
    yy = gx * r[0] + gy * r[1] + gz * r[2]
    big_b = math.sqrt(1.0 - af * af - ag * ag)
    b = 1.0 / (1.0 + big_b)
    sin_f = ag + ((1.0 - ag * ag * b) * yy - b * ag * af * xx) / (a * big_b)
    cos_f = af + ((1.0 - af * af * b) * xx - b * ag * af * yy) / (a * big_b)
    ecc_lon = math.atan2(sin_f, cos_f)
    lam = ecc_lon + ag * cos_f - af * sin_f
    out[0] = math.sqrt(mu / (a * a * a))
    out[1] = af
    out[2] = ag
    out[3] = chi
    out[4] = psi
    out[5] = lam % TWO_PI
    return True


@numba.njit(cache=True)
def _equinoctial_to_cartesian_c(el, dt, mu, out):
    """Complex-valued two-body state at ``dt`` s after the epoch of elements ``el``.

    Vallado & Alfano (2015) eq. 10 with lam(t) = lam0 + n dt; el (6,) and out (6,)
    complex128 so that complex-step derivatives pass through. Kepler's equation
    lam = F + ag cos F - af sin F is solved by Newton's method (complex
    arithmetic; one extra step after convergence settles the imaginary part).
    """
    n, af, ag, chi, psi = el[0], el[1], el[2], el[3], el[4]
    a = cmath.exp(cmath.log(mu / (n * n)) / 3.0)
    lam = el[5] + n * dt
    lam = lam - TWO_PI * math.floor(lam.real / TWO_PI)
    ecc_lon = lam
    done = False
    for _ in range(100):
        c, s = cmath.cos(ecc_lon), cmath.sin(ecc_lon)
        step = (ecc_lon + ag * c - af * s - lam) / (1.0 - ag * s - af * c)
        if abs(step.real) > 1.0:  # safeguard for high eccentricity
            step = step / abs(step.real)
        ecc_lon = ecc_lon - step
        if done:
            break
        if abs(step.real) < 1e-12:
            done = True
    c, s = cmath.cos(ecc_lon), cmath.sin(ecc_lon)
    ag2, af2 = ag * ag, af * af
    b = 1.0 / (1.0 + cmath.sqrt(1.0 - ag2 - af2))
    om_ag2b = 1.0 - ag2 * b
    om_af2b = 1.0 - af2 * b
    afagb = af * ag * b
    xx = a * (om_ag2b * c + afagb * s - af)
    yy = a * (om_af2b * s + afagb * c - ag)
    na2_r = n * a / (1.0 - af * c - ag * s)  # n a^2 / |r|
    xd = na2_r * (afagb * c - om_ag2b * s)
    yd = na2_r * (om_af2b * c - afagb * s)
    chi2, psi2 = chi * chi, psi * psi
    cc = 1.0 + chi2 + psi2
    fx, fy, fz = (1.0 - chi2 + psi2) / cc, 2.0 * chi * psi / cc, -2.0 * chi / cc
    gx, gy, gz = 2.0 * chi * psi / cc, (1.0 + chi2 - psi2) / cc, 2.0 * psi / cc
    out[0] = xx * fx + yy * gx
    out[1] = xx * fy + yy * gy
    out[2] = xx * fz + yy * gz
    out[3] = xd * fx + yd * gx
    out[4] = xd * fy + yd * gy
    out[5] = xd * fz + yd * gz


@numba.njit(cache=True)
def state_and_jacobian(el, dt, mu, x, jac):
    """Two-body state X(t0 + dt) (6,) and Jacobian dX(t0 + dt)/dE(t0) (6, 6) of epoch elements ``el``.

    The Jacobian includes the secular drift lam = lam0 + n dt, so it is the
    linear map from epoch-element deviations to state deviations at time
    t0 + dt used by Hall (2021).
    """
    z = np.empty(6, dtype=np.complex128)
    out = np.empty(6, dtype=np.complex128)
    for k in range(6):
        for j in range(6):
            z[j] = el[j]
        z[k] = el[k] + 1j * _CSTEP
        _equinoctial_to_cartesian_c(z, dt, mu, out)
        for i in range(6):
            jac[i, k] = out[i].imag / _CSTEP
            if k == 0:
                x[i] = out[i].real


# ----------------------------------------------------------------------------- linear algebra

@numba.njit(cache=True)
def clipped_inverse(a, floor, inv):
    """Inverse (into ``inv``) and log-determinant of a symmetric 3x3 matrix, eigenvalues clipped at ``floor``.

    Returns (log det, smallest clipped eigenvalue). Clipping is CARA's NPD
    remediation (eigenvalues below (Fclip * HBR)^2 raised to it).
    """
    sym = 0.5 * (a + np.ascontiguousarray(a.T))
    lam, vec = np.linalg.eigh(sym)
    logdet = 0.0
    for i in range(3):
        if not lam[i] >= floor:
            lam[i] = floor
        logdet += math.log(lam[i])
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(3):
                acc += vec[i, k] * vec[j, k] / lam[k]
            inv[i, j] = acc
    return logdet, lam[0]


@numba.njit(cache=True)
def _congruence(j, q, out):
    """out = j q j^T (symmetrised), all (6, 6)."""
    tmp = j @ q
    full = tmp @ np.ascontiguousarray(j.T)
    for i in range(6):
        for k in range(6):
            out[i, k] = 0.5 * (full[i, k] + full[k, i])


@numba.njit(cache=True)
def _wrap(angle):
    return math.atan2(math.sin(angle), math.cos(angle))


# ----------------------------------------------------------------------------- peak overlap point


@numba.njit(cache=True)
def _linearized_state(xs, jac, e_mean, e_ref, de, out):
    """out = xs + jac @ (e_mean - e_ref), the mean-longitude difference wrapped: the
    Cartesian state (6,) linearized about the reference elements e_ref; de is scratch (6,)."""
    for k in range(6):
        de[k] = e_mean[k] - e_ref[k]
    de[5] = _wrap(de[5])
    for i in range(6):
        acc = xs[i]
        for k in range(6):
            acc += jac[i, k] * de[k]
        out[i] = acc


@numba.njit(cache=True)
def _linearized_densities(t, es1, es2, e10, q10, e20, q20, mu, xs1, xs2, de, x1u, x2u, p1, p2, j1, j2):
    """Both objects' densities at time t (s) linearised about the expansion centres es1, es2 (6,):
    the Jacobians j1, j2 (6, 6) there, the mean states x1u, x2u (6,) (m, m/s) and the state
    covariances p1, p2 (6, 6) of the epoch Gaussians N(e10, q10), N(e20, q20); xs1, xs2, de (6,)
    are scratch."""
    state_and_jacobian(es1, t, mu, xs1, j1)
    state_and_jacobian(es2, t, mu, xs2, j2)
    _linearized_state(xs1, j1, e10, es1, de, x1u)
    _linearized_state(xs2, j2, e20, es2, de, x2u)
    _congruence(j1, q10, p1)
    _congruence(j2, q20, p2)


@numba.njit(cache=True)
def _overlap_position(x1u, x2u, p1, p2, clip, a1inv, a2inv, sig_inv, rhs, mup):
    """Peak of the product of the two position densities (means x1u[:3], x2u[:3] in m, covariances
    p1[:3, :3], p2[:3, :3] in m^2, eigenvalues clipped at ``clip``) into mup (3,), and the inverses
    a1inv, a2inv (3, 3) of the clipped covariances; sig_inv (3, 3) and rhs (3,) are scratch.
    Returns Sigma_p = (A1^-1 + A2^-1)^-1 (3, 3), m^2."""
    clipped_inverse(np.ascontiguousarray(p1[:3, :3]), clip, a1inv)
    clipped_inverse(np.ascontiguousarray(p2[:3, :3]), clip, a2inv)
    # mu_p = Sigma (A1^-1 r1 + A2^-1 r2) = r1 + Sigma A2^-1 (r2 - r1): the second form keeps the
    # metre-level offset instead of differencing ~1e13 products (a near-singular A has a huge inverse).
    for i in range(3):
        acc = 0.0
        for k in range(3):
            sig_inv[i, k] = a1inv[i, k] + a2inv[i, k]
            acc += a2inv[i, k] * (x2u[k] - x1u[k])
        rhs[i] = acc
    sig = np.linalg.inv(sig_inv)
    for i in range(3):
        mup[i] = x1u[i] + sig[i, 0] * rhs[0] + sig[i, 1] * rhs[1] + sig[i, 2] * rhs[2]
    return sig


@numba.njit(cache=True)
def _conditioned_velocity(xu, p, a_inv, mup, out):
    """Mean velocity (3,) m/s of one object conditioned on its position being mup (3,) m:
    v + B A^-1 (mu_p - r), with (r, v) = xu (6,), B = p[3:, :3] and a_inv (3, 3) = A^-1."""
    for i in range(3):
        acc = xu[3 + i]
        for k in range(3):
            for m in range(3):
                acc += p[3 + i, k] * a_inv[k, m] * (mup[m] - xu[m])
        out[i] = acc


@numba.njit(cache=True)
def _epoch_centre(mup, vp, t, mu, el_new, es):
    """The expansion centre (mup, vp) at time t (s) carried back to the epoch, into es (6,)
    (el_new (6,) scratch). Returns False (es unchanged) for an unbound state."""
    if not cartesian_to_equinoctial(mup, vp, mu, el_new):
        return False
    el_new[5] = (el_new[5] - el_new[0] * t) % TWO_PI
    es[:] = el_new
    return True


@numba.njit(cache=True)
def _overlap_converged(it, sig, hbr, mup, mup_old, mup_old2):
    """Whether the iteration ``it`` of :func:`peak_overlap` has converged: the step of mu_p
    (mup - mup_old, m) in the Mahalanobis metric of (sig + hbr^2 I) below a tolerance growing
    from 1e-8 (up to iteration 25) to 1e-3 (from 35), or, after 15, a two-cycle (mup within
    1e-8 of mup_old2)."""
    metric = sig.copy()
    for i in range(3):
        metric[i, i] += hbr * hbr
    metric_inv = np.linalg.inv(metric)
    d = mup - mup_old
    step2 = d @ metric_inv @ d
    if it <= 25:
        tol = 1e-8
    elif it <= 35:
        frac = (it - 25) / 10.0
        tol = math.exp((1.0 - frac) * math.log(1e-8) + frac * math.log(1e-3))
    else:
        tol = 1e-3
    if step2 <= tol:
        return True
    if it > 15:
        d2 = mup - mup_old2
        if d2 @ metric_inv @ d2 <= 1e-8:  # two-cycle: accept
            return True
    return False


@numba.njit(cache=True)
def peak_overlap(t, e10, q10, e20, q20, hbr, mu, fclip, maxiter, x1u, x2u, p1, p2, j1, j2):
    """Linearise both objects' curvilinear densities about their peak-overlap point at time t.

    Each object's epoch (TCA) elements are Gaussian, N(e0, q0). At time t its
    state is X(t; E0); linearised about an expansion centre Es the density is
    Gaussian with mean ``Xs + J (e0 - Es)`` and covariance ``J q0 J^T``,
    J = dX(t)/dE0 at Es (Hall 2021). The expansion centres are
    iterated to the peak of the product of the two position densities,
    ``mu_p = (A1^-1 + A2^-1)^-1 (A1^-1 r1 + A2^-1 r2)``, each with the
    velocity conditioned on being there, ``v_k + B_k A_k^-1 (mu_p - r_k)``
    (Hall 2021). Convergence: the step of mu_p in the Mahalanobis
    metric of (Sigma_p + HBR^2 I) below 1e-8 (relaxed to 1e-3 after 25
    iterations, with damping after 35, as CARA's ``PeakOverlapPos``).

    Outputs (filled): x1u, x2u (6,) linearised mean states; p1, p2 (6, 6) state
    covariances; j1, j2 (6, 6) Jacobians at the final centres.
    Returns a status code (STATUS_OK, STATUS_NOT_CONVERGED, STATUS_UNBOUND).
    """
    clip = (fclip * hbr) ** 2
    es1 = e10.copy()
    es2 = e20.copy()
    xs1 = np.empty(6)
    xs2 = np.empty(6)
    de = np.empty(6)
    a1inv = np.empty((3, 3))
    a2inv = np.empty((3, 3))
    sig_inv = np.empty((3, 3))
    mup = np.empty(3)
    mup_old = np.zeros(3)
    mup_old2 = np.zeros(3)
    rhs = np.empty(3)
    vp1 = np.empty(3)
    vp2 = np.empty(3)
    el_new = np.empty(6)
    final = False
    for it in range(maxiter + 2):
        _linearized_densities(t, es1, es2, e10, q10, e20, q20, mu, xs1, xs2, de, x1u, x2u, p1, p2, j1, j2)
        if final:
            return STATUS_OK
        if it > maxiter:
            return STATUS_NOT_CONVERGED
        sig = _overlap_position(x1u, x2u, p1, p2, clip, a1inv, a2inv, sig_inv, rhs, mup)
        if it > 35:
            for i in range(3):
                mup[i] = 0.5 * (mup[i] + mup_old[i])
        # new expansion centres: (mu_p, velocities conditioned on it) at t, carried back to the epoch
        _conditioned_velocity(x1u, p1, a1inv, mup, vp1)
        _conditioned_velocity(x2u, p2, a2inv, mup, vp2)
        if not _epoch_centre(mup, vp1, t, mu, el_new, es1):
            return STATUS_UNBOUND
        if not _epoch_centre(mup, vp2, t, mu, el_new, es2):
            return STATUS_UNBOUND
        if it > 0 and _overlap_converged(it, sig, hbr, mup, mup_old, mup_old2):
            final = True
        mup_old2[:] = mup_old
        mup_old[:] = mup
    return STATUS_NOT_CONVERGED


# ----------------------------------------------------------------------------- collision rate

@numba.njit(cache=True)
def sphere_flux(ru, vu, ps, hbr, fclip, nodes, weights):
    """Collision rate dNc/dt (1/s): inward flux of the relative-state density through the HBR sphere.

    ru, vu: (3,) relative mean position (m) and velocity (m/s); ps: (6, 6)
    relative state covariance; nodes (N, 3), weights (N,) a unit-sphere rule.

    With A, B, C the position, velocity-position and velocity blocks of ps, the
    relative velocity at position r is Gaussian with mean vu + B A^-1 (r - ru)
    and covariance C - B A^-1 B^T (Coppola 2012a eq. 31). On the sphere point
    r = R u its inward radial component -u.v then has mean -nu0 and variance
    s^2 = u^T (C - B A^-1 B^T) u, and the expected inward speed is
    E[max(0, -u.v)] = s/sqrt(2 pi) [exp(-x^2) - sqrt(pi) x erfc(x)],
    x = nu0 / (s sqrt 2) (Coppola 2012a eqs. 36-37; -> max(0, -nu0) as s -> 0,
    eq. 39). Where rounding makes s^2 <= 0 that continuous limit is used; CARA's
    ``Pc3D_Hall`` uses max(0, -u.vu) there (dropping the B A^-1 term), which moves
    Alfano case 6 by 3.8e-4. The rate is R^2 times the sphere integral of that speed times the
    position density N3(R u; ru, A) (Hall 2021).

    Returns (rate, MD2 of ru, first-order min MD2 over the sphere surface,
    number of nodes whose contribution exceeds 1e-3 of the largest: with too few
    the sphere rule does not resolve the integrand, as when R >> a position sigma).
    """
    a_inv = np.empty((3, 3))
    logdet, _ = clipped_inverse(np.ascontiguousarray(ps[:3, :3]), (fclip * hbr) ** 2, a_inv)
    b = np.ascontiguousarray(ps[3:, :3])
    bs = b @ a_inv
    csp = np.ascontiguousarray(ps[3:, 3:]) - bs @ np.ascontiguousarray(b.T)
    air = a_inv @ ru
    md2 = ru @ air
    ms2 = md2 - 2.0 * hbr * math.sqrt(air @ air)
    if ms2 > MD2_CUT:
        return 0.0, md2, ms2, 0
    log_z = 1.5 * _LOG_2PI + 0.5 * logdet
    total = 0.0
    dr = np.empty(3)
    terms = np.zeros(nodes.shape[0])
    for p in range(nodes.shape[0]):
        ux, uy, uz = nodes[p, 0], nodes[p, 1], nodes[p, 2]
        dr[0] = hbr * ux - ru[0]
        dr[1] = hbr * uy - ru[1]
        dr[2] = hbr * uz - ru[2]
        m2 = 0.0
        for i in range(3):
            m2 += dr[i] * (a_inv[i, 0] * dr[0] + a_inv[i, 1] * dr[1] + a_inv[i, 2] * dr[2])
        expo = log_z + 0.5 * m2
        if expo > 745.0:
            continue
        nu0 = 0.0
        s2 = 0.0
        for i in range(3):
            ui = nodes[p, i]
            nu0 += ui * (vu[i] + bs[i, 0] * dr[0] + bs[i, 1] * dr[1] + bs[i, 2] * dr[2])
            s2 += ui * (csp[i, 0] * ux + csp[i, 1] * uy + csp[i, 2] * uz)
        if s2 > 0.0:
            s = math.sqrt(s2)
            x = nu0 / (s * _SQRT_2)
            speed = s * (math.exp(-x * x) - _SQRT_PI * x * math.erfc(x)) / _SQRT_2PI
        else:
            speed = max(0.0, -nu0)
        terms[p] = weights[p] * speed * math.exp(-expo)
        total += terms[p]
    big = terms.max()
    resolved = 0
    for p in range(nodes.shape[0]):
        if terms[p] > 1e-3 * big:
            resolved += 1
    return hbr * hbr * total, md2, ms2, resolved


@numba.njit(cache=True)
def _one_time(t, e10, q10, g1, e20, q20, g2, s12, hbr, mu, fclip, nodes, weights, do_flux, result):
    x1u = np.empty(6)
    x2u = np.empty(6)
    p1 = np.empty((6, 6))
    p2 = np.empty((6, 6))
    j1 = np.empty((6, 6))
    j2 = np.empty((6, 6))
    status = peak_overlap(t, e10, q10, e20, q20, hbr, mu, fclip, 100, x1u, x2u, p1, p2, j1, j2)
    result[5] = status
    if status != STATUS_OK:
        result[0] = np.nan
        result[1] = np.nan
        result[2] = np.nan
        result[3] = np.nan
        result[4] = np.nan
        result[6] = 0.0
        return
    ps = p1 + p2
    if s12 != 0.0:  # cross-correlation correction, Casali (2018) eq. 11, Hall (2021) eq. 57
        gc1 = j1 @ g1
        gc2 = j2 @ g2
        for i in range(6):
            for k in range(6):
                ps[i, k] -= s12 * (gc2[i] * gc1[k] + gc1[i] * gc2[k])
    ru = x2u[:3] - x1u[:3]
    vu = x2u[3:] - x1u[3:]
    a_inv = np.empty((3, 3))
    logdet, lam_min = clipped_inverse(np.ascontiguousarray(ps[:3, :3]), (fclip * hbr) ** 2, a_inv)
    result[2] = logdet
    result[3] = math.sqrt(vu @ vu)
    result[4] = lam_min
    if do_flux:
        rate, md2, _, resolved = sphere_flux(ru, vu, ps, hbr, fclip, nodes, weights)
        result[0] = rate if rate > 1e-300 else 0.0
        result[1] = md2
        result[6] = resolved
    else:
        result[0] = np.nan
        result[1] = ru @ a_inv @ ru
        result[6] = 0.0


@numba.njit(parallel=True, cache=True)
def encounter_rates(times, e10, q10, g1, e20, q20, g2, s12, hbr, mu, fclip, nodes, weights, do_flux):
    """Collision rate and peak-overlap quantities at several times (s from the elements' epoch).

    e10, e20: (6,) epoch elements; q10, q20: (6, 6) their covariances; g1, g2:
    (6,) epoch-element DCP sensitivity vectors and s12 the product of the DCP
    sigmas (0 for no cross-correlation); hbr (m); mu (m^3/s^2); fclip the
    eigenvalue clipping factor; nodes, weights a unit-sphere rule; do_flux False
    skips the sphere integral (only the peak-overlap quantities are wanted).

    Returns (T, 7): [dNc/dt (1/s), MD2 at the POP, log det A (m^6), |v_rel| (m/s),
    smallest eigenvalue of A after clipping (m^2), status, sphere nodes that
    matter (see :func:`sphere_flux`)]. Rows that did not converge hold NaN and
    their status.
    """
    out = np.empty((times.shape[0], 7))
    for k in numba.prange(times.shape[0]):
        _one_time(times[k], e10, q10, g1, e20, q20, g2, s12, hbr, mu, fclip, nodes, weights, do_flux, out[k])
    return out
