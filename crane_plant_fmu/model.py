r"""Nonlinear 3D overhead crane with PM DC drives, stiction and encoders (pure core).

Generalized coordinates :math:`q = (x, y, l, \theta_x, \theta_y)` (the paper's eqs. 1-15).
The five equations (4), (5), (7)-(9) are linear in :math:`\ddot q`:

.. math::  M(q)\,\ddot q = b(q, \dot q, v_a),\qquad
           M = \mathrm{diag}(J_{ex}/r_x, J_{ey}/r_y, J_{el}/r_l, 0, 0) + m\,J_p^T J_p .

The swing block of :math:`m J_p^T J_p` is diagonal, :math:`\mathrm{diag}(m l^2 C_y^2, m l^2)`,
so eliminating :math:`\ddot\theta` with (4)-(5) leaves a 3x3 system for the drives whose
matrix is a diagonal plus a rank-one term,

.. math::  S = \mathrm{diag}(J_{ei}/r_i) + m\,w w^T,\qquad w = (S_x C_y,\ S_y,\ 1),

(:math:`w` is the rope direction seen by the drives), and whose right-hand side is the drive
force plus the rope's pull along :math:`w`.  Solved in closed form, each drive accelerates
under its motor, friction and damping plus the rope tension :math:`\lambda` times
:math:`w_i` (see :meth:`PlantModel._accelerations`).  A stuck drive is a constraint: its row
and column are dropped, which keeps the form, so the same formula solves every stick/slip
mode, and the friction that holds it is :math:`K_e u + r \lambda w_i`.

Everything here is plain Python floats: a 5x5 numpy solve per evaluation costs more
than the whole closed-form solve.
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass

from cranefmi.variables import TableParameters
from .variables import VARIABLES

_sin, _cos, _floor, _isfinite = math.sin, math.cos, math.floor, math.isfinite

#: largest number of stick/slip events handled inside one sub-step
MAX_EVENTS_PER_SUBSTEP = 8
#: largest number of RK4 sub-steps of one doStep (an absurd step size is refused, not run for hours)
MAX_SUBSTEPS_PER_STEP = 1_000_000


class PlantError(Exception):
    """The plant cannot continue (invalid parameters or the state left the valid region)."""


@dataclass
class PlantParameters(TableParameters):
    """Physical parameters of the rig; defaults are the paper's (see ``variables.py``).

    Per axis i in {x, y, l}: ``J_ei`` [kg.m], ``B_ei`` [kg.m/s], ``r_gi`` [-], ``R_pi`` [m],
    ``K_ei`` [N.m/V], ``alpha1_i``, ``alpha2_i`` [N.m]; load ``m`` [kg], ``g`` [m/s^2], drive
    limit ``u_max`` [V], ``encoder_ppr``, ``friction`` switch, ``max_substep`` [s] and the
    initial state ``x0, y0, l0`` [m], ``theta_x0, theta_y0`` [rad], ``omega_x0, omega_y0``
    [rad/s], ``v_l0`` [m/s].
    """

    J_ex: float; B_ex: float; r_gx: float; R_px: float; K_ex: float; alpha1_x: float; alpha2_x: float
    J_ey: float; B_ey: float; r_gy: float; R_py: float; K_ey: float; alpha1_y: float; alpha2_y: float
    J_el: float; B_el: float; r_gl: float; R_pl: float; K_el: float; alpha1_l: float; alpha2_l: float
    m: float; g: float; u_max: float; encoder_ppr: int; friction: bool; max_substep: float
    x0: float; y0: float; l0: float; theta_x0: float; theta_y0: float
    omega_x0: float; omega_y0: float; v_l0: float
    encoder_noise: float = 0.0; noise_seed: int = 0
    sensor_fault: int = 0; sensor_fault_start: float = 0.0; sensor_fault_end: float = 0.0

    TABLE = VARIABLES
    KIND = "plant"

    def r(self, axis: str) -> float:
        """Drive ratio r_i = r_gi * R_pi [m]."""
        return getattr(self, f"r_g{axis}") * getattr(self, f"R_p{axis}")


class PlantModel:
    """The crane plant: state, stick/slip mode, sub-stepped RK4, measurements.

    Parameters
    ----------
    params : PlantParameters

    Notes
    -----
    State ``s = (x, y, l, theta_x, theta_y, v_x, v_y, v_l, omega_x, omega_y)`` [m, rad, m/s,
    rad/s].  ``direction[i]`` of drive i is +1 or -1 while it slides (it selects alpha1 or
    -alpha2 of eq. 15) and 0 while it sticks.
    """

    def __init__(self, params: PlantParameters):
        self.p = params
        p = params
        self.m, self.g = float(p.m), float(p.g)
        self.r = tuple(p.r(a) for a in "xyl")
        J = (p.J_ex, p.J_ey, p.J_el)
        B = (p.B_ex, p.B_ey, p.B_el)
        K = (p.K_ex, p.K_ey, p.K_el)
        # each parameter is in its range, but their products and quotients can still leave the
        # floats (r_g*R_p underflows to 0, J_e/r overflows): refuse that here, naming them
        for i, a in enumerate("xyl"):
            r, ratio = self.r[i], f"(r_g{a}*R_p{a})"
            if not (_isfinite(r) and r > 0.0):
                raise PlantError(f"drive ratio r_g{a}*R_p{a} = {r!r} m is not a finite number > 0")
            for what, value, least in ((f"J_e{a}/{ratio}", J[i] / r, 0.0), (f"{ratio}/J_e{a}", r / J[i], 0.0),
                                       (f"B_e{a}/{ratio}", B[i] / r, None), (f"K_e{a}/{ratio}", K[i] / r, 0.0),
                                       (f"encoder resolution 2*pi*R_p{a}/encoder_ppr",
                                        2.0 * math.pi * getattr(p, f"R_p{a}") / p.encoder_ppr, 0.0)):
                if not _isfinite(value) or (least is not None and not value > least):
                    raise PlantError(f"{what} = {value!r} is not a finite number "
                                     f"{'> 0' if least is not None else '>= 0'}")
        self.mass = tuple(J[i] / self.r[i] for i in range(3))          # J_e/r  [kg]
        self.inv_mass = tuple(1.0 / mi for mi in self.mass)
        self.damp = tuple(B[i] / self.r[i] for i in range(3))          # B_e/r  [kg/s]
        self.gain = tuple(K[i] / self.r[i] for i in range(3))          # K_e/r  [N/V]
        self.alpha1 = (p.alpha1_x, p.alpha1_y, p.alpha1_l) if p.friction else (0.0, 0.0, 0.0)
        self.alpha2 = (p.alpha2_x, p.alpha2_y, p.alpha2_l) if p.friction else (0.0, 0.0, 0.0)
        self.friction = bool(p.friction)
        self.u_max = float(p.u_max)
        two_pi = 2.0 * math.pi
        self.resolution = (two_pi * p.R_px / p.encoder_ppr, two_pi * p.R_py / p.encoder_ppr,
                           two_pi * p.R_pl / p.encoder_ppr, two_pi / p.encoder_ppr, two_pi / p.encoder_ppr)
        self.s = (float(p.x0), float(p.y0), float(p.l0), float(p.theta_x0), float(p.theta_y0),
                  0.0, 0.0, float(p.v_l0), float(p.omega_x0), float(p.omega_y0))
        self.origin = self.s[:5]   # incremental encoders count from the initial state
        self.check_state(0.0)
        self.time = 0.0
        # sensor faults: Gaussian count noise (seeded) and a freeze/dropout window
        self.noise_sigma = float(p.encoder_noise)
        self._rng = random.Random(int(p.noise_seed))
        self._noise = (0.0, 0.0, 0.0, 0.0, 0.0)
        self.fault = (int(p.sensor_fault), float(p.sensor_fault_start), float(p.sensor_fault_end))
        self._held = None                       # readings held while the fault window is open
        self._lost = (0.0, 0.0, 0.0, 0.0, 0.0)  # motion missed by a dropout, kept as an offset
        self._readings = self._measure()
        # a drive at rest under friction starts stuck; the first sub-step decides breakaway
        v0 = self.s[5:8]
        self.direction = [0 if (self.friction and v == 0.0) else (1 if v >= 0.0 else -1) for v in v0]
        self.u = (0.0, 0.0, 0.0)
        self.f_wind = (0.0, 0.0)
        self.events = 0
        self._set_mode()

    # -- inputs and mode -------------------------------------------------------------------
    def set_inputs(self, u_x: float, u_y: float, u_l: float, f_wind_x: float = 0.0, f_wind_y: float = 0.0):
        """Hold armature voltages [V] (clipped to +-u_max) and wind forces [N] over the next step."""
        um = self.u_max
        self.u = (min(max(u_x, -um), um), min(max(u_y, -um), um), min(max(u_l, -um), um))
        self.f_wind = (float(f_wind_x), float(f_wind_y))
        self._set_mode()

    def _set_mode(self):
        """Pre-compute the per-drive terms of the current inputs and stick/slip mode.

        ``_drive[i] = (K_ei.u_i - f_cfi)/r_i`` [N] with the sliding friction of the mode
        (none while stuck: the constraint force replaces it), ``_inv[i] = r_i/J_ei`` [1/kg]
        of a sliding drive and 0 for a stuck one (its acceleration is then exactly 0).
        """
        (dx, dy, dl), (gx, gy, gl), (ux, uy, ul) = self.direction, self.gain, self.u
        (a1x, a1y, a1l), (a2x, a2y, a2l) = self.alpha1, self.alpha2
        (rx, ry, rl), (ix, iy, il) = self.r, self.inv_mass
        self._drive = (gx * ux - (a1x if dx > 0 else -a2x if dx < 0 else 0.0) / rx,
                       gy * uy - (a1y if dy > 0 else -a2y if dy < 0 else 0.0) / ry,
                       gl * ul - (a1l if dl > 0 else -a2l if dl < 0 else 0.0) / rl)
        self._inv = (ix if dx else 0.0, iy if dy else 0.0, il if dl else 0.0)

    # -- dynamics ---------------------------------------------------------------------------------
    def derivatives(self, s):
        """Time derivative of the state in the current mode (10-tuple)."""
        x, y, l, tx, ty, vx, vy, vl, wx, wy = s
        ax, ay, al, ddx, ddy = self._accelerations(l, tx, ty, vx, vy, vl, wx, wy)[:5]
        return (vx, vy, vl, wx, wy, ax, ay, al, ddx, ddy)

    def _accelerations(self, l, tx, ty, vx, vy, vl, wx, wy):
        r"""Accelerations (x'', y'', l'', theta_x'', theta_y'') of the current mode, and the rope tension.

        Substituting (4)-(5) into the drive rows leaves, per drive i with
        :math:`e_i = (K_{ei} u_i - f_{cfi} - B_{ei} \dot d_i)/r_i` and the rope direction
        :math:`w = (S_x C_y, S_y, 1)`,

        .. math::  (J_{ei}/r_i)\,\ddot d_i = e_i + \lambda\,w_i,\qquad
                   \lambda = \frac{m T + w\cdot F_w - m\,w\cdot D^{-1}e}{1 + m\,w\cdot D^{-1}w},

        :math:`T = l (C_y^2 \dot\theta_x^2 + \dot\theta_y^2) + g C_x C_y` (the centripetal and
        gravity terms): :math:`\lambda` [N] is the rope tension.  A stuck drive has
        :math:`D^{-1}_{ii} = 0`.  Returns (x'', y'', l'', theta_x'', theta_y'', lambda).
        """
        Sx, Cx, Sy, Cy = _sin(tx), _cos(tx), _sin(ty), _cos(ty)
        m, g = self.m, self.g
        fwx, fwy = self.f_wind
        dx, dy, dl = self._drive
        bx, by, bl = self.damp
        ix, iy, il = self._inv
        w1 = Sx * Cy
        ex, ey, el = ix * (dx - bx * vx), iy * (dy - by * vy), il * (dl - bl * vl)      # D^-1 e
        q1, q2 = ix * w1, iy * Sy                                                       # D^-1 w
        tension = ((m * (l * (Cy * Cy * wx * wx + wy * wy) + g * Cx * Cy) + w1 * fwx + Sy * fwy
                    - m * (w1 * ex + Sy * ey + el)) / (1.0 + m * (w1 * q1 + Sy * q2 + il)))
        ax, ay, al = ex + tension * q1, ey + tension * q2, el + tension * il
        # swing equations (4), (5):  l.Cy.tx'' + Cx.x'' = rho_x ;  l.ty'' + Cy.y'' - Sx.Sy.x'' = rho_y
        rho_x = Cx * fwx / m - (2.0 * Cy * vl * wx - 2.0 * l * Sy * wx * wy + g * Sx)
        rho_y = (Cy * fwy - Sx * Sy * fwx) / m - (2.0 * vl * wy + l * Cy * Sy * wx * wx + g * Cx * Sy)
        return (ax, ay, al, (rho_x - Cx * ax) / (l * Cy), (rho_y - Cy * ay + Sx * Sy * ax) / l, tension)

    def _rk4(self, s, h, a1=None):
        """One classical Runge-Kutta step of size h [s] in the current mode.

        ``a1``: the accelerations at ``s`` in this mode, when the caller already has them.
        """
        acc = self._accelerations
        x, y, l, tx, ty, vx, vy, vl, wx, wy = s
        h2 = 0.5 * h
        if a1 is None:
            a1 = acc(l, tx, ty, vx, vy, vl, wx, wy)
        vx2, vy2, vl2, wx2, wy2 = vx + h2 * a1[0], vy + h2 * a1[1], vl + h2 * a1[2], wx + h2 * a1[3], wy + h2 * a1[4]
        a2 = acc(l + h2 * vl, tx + h2 * wx, ty + h2 * wy, vx2, vy2, vl2, wx2, wy2)
        vx3, vy3, vl3, wx3, wy3 = vx + h2 * a2[0], vy + h2 * a2[1], vl + h2 * a2[2], wx + h2 * a2[3], wy + h2 * a2[4]
        a3 = acc(l + h2 * vl2, tx + h2 * wx2, ty + h2 * wy2, vx3, vy3, vl3, wx3, wy3)
        vx4, vy4, vl4, wx4, wy4 = vx + h * a3[0], vy + h * a3[1], vl + h * a3[2], wx + h * a3[3], wy + h * a3[4]
        a4 = acc(l + h * vl3, tx + h * wx3, ty + h * wy3, vx4, vy4, vl4, wx4, wy4)
        h6 = h / 6.0
        return (
            x + h6 * (vx + 2.0 * (vx2 + vx3) + vx4),
            y + h6 * (vy + 2.0 * (vy2 + vy3) + vy4),
            l + h6 * (vl + 2.0 * (vl2 + vl3) + vl4),
            tx + h6 * (wx + 2.0 * (wx2 + wx3) + wx4),
            ty + h6 * (wy + 2.0 * (wy2 + wy3) + wy4),
            vx + h6 * (a1[0] + 2.0 * (a2[0] + a3[0]) + a4[0]),
            vy + h6 * (a1[1] + 2.0 * (a2[1] + a3[1]) + a4[1]),
            vl + h6 * (a1[2] + 2.0 * (a2[2] + a3[2]) + a4[2]),
            wx + h6 * (a1[3] + 2.0 * (a2[3] + a3[3]) + a4[3]),
            wy + h6 * (a1[4] + 2.0 * (a2[4] + a3[4]) + a4[4]),
        )

    # -- stick / slip -----------------------------------------------------------------------------
    def _update_stuck(self):
        """Release every stuck drive whose holding torque exceeds its static friction.

        Returns the accelerations at the current state in the final mode (for the first
        Runge-Kutta stage), or None when no drive is stuck.
        """
        direction = self.direction
        if not self.friction or 0 not in direction:
            return None
        r, alpha1, alpha2 = self.r, self.alpha1, self.alpha2
        for _ in range(3):
            s = self.s
            acc = self._accelerations(s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9])
            # friction torque stuck drive i needs to stay still (velocity 0, no sliding friction in
            # its drive term): r_i (K_ei u_i / r_i + lambda w_i), the motor plus the rope's pull
            tension, drive = acc[5], self._drive
            w = (_sin(s[3]) * _cos(s[4]), _sin(s[4]), 1.0)
            # release the drive that is furthest past its breakaway level first; releasing it
            # changes what the others have to hold
            best, excess, sign = -1, 0.0, 0
            for i in range(3):
                if direction[i] != 0:
                    continue
                hold = r[i] * (drive[i] + tension * w[i])
                if hold - alpha1[i] > excess:
                    best, excess, sign = i, hold - alpha1[i], 1
                elif -alpha2[i] - hold > excess:
                    best, excess, sign = i, -alpha2[i] - hold, -1
            if best < 0:
                return acc
            direction[best] = sign
            self._set_mode()
            if 0 not in direction:
                return None
        return None

    def _stop(self, i):
        """Bring sliding drive i to rest with a constraint impulse and mark it stuck.

        The impulse ``M.dq' = lambda.e_i`` removes the drive's (small, residual) velocity and
        changes the others consistently with the coupling: it never adds energy.
        """
        s = self.s
        l, tx, ty = s[2], s[3], s[4]
        v = s[5 + i]
        Sx, Cx, Sy, Cy = _sin(tx), _cos(tx), _sin(ty), _cos(ty)
        m = self.m
        ix, iy, il = self._inv
        w1, w2 = Sx * Cy, Sy
        z = [0.0, 0.0, 0.0]
        z[i] = self._inv[i]
        q1, q2 = ix * w1, iy * w2
        k = m * (w1 * z[0] + w2 * z[1] + z[2]) / (1.0 + m * (w1 * q1 + w2 * q2 + il))
        dvx, dvy, dvl = z[0] - k * q1, z[1] - k * q2, z[2] - k * il
        dwx = -Cx * dvx / (l * Cy)
        dwy = (Sx * Sy * dvx - Cy * dvy) / l
        lam = -v / (dvx, dvy, dvl)[i]
        new = list(s)
        new[5] += lam * dvx
        new[6] += lam * dvy
        new[7] += lam * dvl
        new[8] += lam * dwx
        new[9] += lam * dwy
        new[5 + i] = 0.0
        self.s = tuple(new)
        self.direction[i] = 0
        self._set_mode()
        self.events += 1

    def _advance(self, h):
        """Integrate over h [s] in one sub-step, splitting it at every stop of a sliding drive."""
        remaining = h
        for _ in range(MAX_EVENTS_PER_SUBSTEP):
            a1 = self._update_stuck()
            s = self.s
            new = self._rk4(s, remaining, a1)
            if not self.friction:
                self.s = new
                return
            hit, frac = -1, 1.0
            for i in range(3):
                d = self.direction[i]
                if d != 0 and d * new[5 + i] < 0.0:
                    v0 = d * s[5 + i]
                    f = v0 / (v0 - d * new[5 + i]) if v0 > 0.0 else 0.0
                    if f < frac:
                        hit, frac = i, f
            if hit < 0:
                self.s = new
                return
            # secant refinement of the moment the drive's velocity reaches zero
            d = self.direction[hit]
            lo, hi = 0.0, 1.0
            vlo, vhi = d * s[5 + hit], d * new[5 + hit]
            for _ in range(3):
                if frac <= 0.0:
                    break
                trial = self._rk4(s, frac * remaining)
                vt = d * trial[5 + hit]
                if vt > 0.0:
                    lo, vlo = frac, vt
                else:
                    hi, vhi = frac, vt
                if abs(vt) < 1e-15:
                    break
                frac = lo + (hi - lo) * vlo / (vlo - vhi)
            if frac > 0.0:
                self.s = self._rk4(s, frac * remaining)
            self._stop(hit)
            remaining -= frac * remaining
            if remaining <= 1e-15:
                return
        # too many events in one sub-step: accept the remainder without splitting further
        self.s = self._rk4(self.s, remaining)

    def step(self, h: float, t: float = None):
        """Advance the plant by one communication step h [s] with the inputs held.

        ``t`` is the communication point the step starts from (the importer's time); without it
        the plant counts its own time.
        """
        if not (_isfinite(h) and h > 0.0):
            raise PlantError(f"step size h = {h!r} s is not a finite number > 0")
        ratio = h / self.p.max_substep
        if not ratio <= MAX_SUBSTEPS_PER_STEP:
            raise PlantError(f"step size h = {h!r} s would take {ratio:.6g} RK4 sub-steps of at most "
                             f"max_substep = {self.p.max_substep!r} s; at most {MAX_SUBSTEPS_PER_STEP} per doStep")
        n = max(1, int(math.ceil(ratio - 1e-9)))
        hs = h / n
        try:
            for _ in range(n):
                self._advance(hs)
        except (ValueError, ArithmeticError) as err:
            # sin/cos of an infinite angle, a division by l = 0 within a stage: the state has
            # left the floats (or the valid region) before check_state could see it
            raise PlantError(f"state is no longer finite in the step from t = {self.time:.6g} s "
                             f"(h = {h!r} s): {type(err).__name__}: {err}") from None
        self.time = (self.time if t is None else t) + h
        self.check_state(self.time)
        if self.noise_sigma > 0.0:
            gauss, sigma = self._rng.gauss, self.noise_sigma
            self._noise = (gauss(0.0, sigma), gauss(0.0, sigma), gauss(0.0, sigma), gauss(0.0, sigma),
                           gauss(0.0, sigma))
        self._readings = self._measure()

    # -- checks and outputs ---------------------------------------------------------------------
    def check_state(self, t: float):
        """Raise PlantError when the state leaves l > 0, |theta| < pi/2 or is not finite."""
        s = self.s
        total = sum(s)
        if total - total != 0.0:          # NaN or inf anywhere makes the sum NaN or inf
            raise PlantError(f"state is no longer finite at t = {t:.6g} s: {s}")
        if s[2] <= 0.0:
            raise PlantError(f"rope length l = {s[2]:.6g} m left the valid region l > 0 at t = {t:.6g} s")
        for name, angle in (("theta_x", s[3]), ("theta_y", s[4])):
            if abs(angle) >= 0.5 * math.pi:
                raise PlantError(f"swing angle {name} = {angle:.6g} rad left the valid region "
                                 f"|{name}| < pi/2 at t = {t:.6g} s")

    def energy(self, s=None) -> float:
        """Total energy [J]: sum (J_ei/r_i) d_i'^2/2 + m |p'|^2/2 + m g p_z."""
        return self.outputs(s)[-1]

    def measurements(self, s=None):
        """Encoder readings (x, y, l, theta_x, theta_y): counts since start times resolution."""
        return self.outputs(s)[:5]

    def set_time(self, t: float):
        """The time of the current state [s] (the importer's start time at initialization)."""
        self.time = float(t)
        self._held = None
        self._readings = self._measure()

    def _faulty(self, readings):
        """Readings through the fault window of ``fault`` = (mode, start, end) at ``self.time``."""
        mode, start, end = self.fault
        inside = start <= self.time < end
        if inside:
            if self._held is None:
                self._held = readings
            return self._held
        if self._held is not None:
            if mode == 2:   # the counts missed while the window was open are never recovered
                self._lost = tuple(lost + r - h for lost, r, h in zip(self._lost, readings, self._held))
            self._held = None
        if mode == 2:
            return tuple(r - lost for r, lost in zip(readings, self._lost))
        return readings

    def _quantize(self, s, noise):
        """Encoder readings of state ``s``: whole counts since the initial state (incremental
        encoders; the count error ``noise`` added before rounding) times the resolution
        2.pi.R_p/ppr or 2.pi/ppr."""
        (ox, oy, ol, otx, oty), (rx, ry, rl, rtx, rty) = self.origin, self.resolution
        nx, ny, nl, ntx, nty = noise
        return (ox + rx * _floor((s[0] - ox) / rx + nx + 0.5), oy + ry * _floor((s[1] - oy) / ry + ny + 0.5),
                ol + rl * _floor((s[2] - ol) / rl + nl + 0.5), otx + rtx * _floor((s[3] - otx) / rtx + ntx + 0.5),
                oty + rty * _floor((s[4] - oty) / rty + nty + 0.5))

    def _measure(self):
        """Readings of the current state with noise and faults; called once per step."""
        readings = self._quantize(self.s, self._noise)
        return self._faulty(readings) if self.fault[0] else readings

    def outputs(self, s=None):
        """All outputs in the order of ``variables.OUTPUTS`` (readings: those of the last step)."""
        x, y, l, tx, ty, vx, vy, vl, wx, wy = self.s if s is None else s
        Sx, Cx, Sy, Cy = _sin(tx), _cos(tx), _sin(ty), _cos(ty)
        px = vx + vl * Sx * Cy + l * Cx * Cy * wx - l * Sx * Sy * wy
        py = vy + vl * Sy + l * Cy * wy
        pz = -vl * Cx * Cy + l * Sx * Cy * wx + l * Cx * Sy * wy
        mx, my, ml = self.mass
        m = self.m
        energy = (0.5 * (mx * vx * vx + my * vy * vy + ml * vl * vl)
                  + 0.5 * m * (px * px + py * py + pz * pz) - m * self.g * l * Cx * Cy)
        readings = self._readings if s is None else self._quantize(s, (0.0,) * 5)
        return (*readings,
                x, vx, y, vy, l, vl, tx, wx, ty, wy,
                x + l * Sx * Cy, y + l * Sy, -l * Cx * Cy, energy)
