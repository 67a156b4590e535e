r"""Nonlinear 3D overhead crane with PM DC drives, stiction and encoders (pure core).

:class:`PlantModel` holds the state, the stick/slip mode and the encoders, and advances them:
sub-steps of classical RK4, each split at every stop of a sliding drive.  The laws it
integrates (the paper's eqs. 1-15, the rope tension's closed form, breakaway, the stop
impulse, the ``l_hook`` rigging beyond the paper) are stated once, in
:mod:`crane_plant_fmu.dynamics`.

Whenever the stick/slip mode or the wind changes, the model builds the mode's record
(:class:`~crane_plant_fmu.dynamics.Mode`) and picks its fast kernel from
``rk4_modes.KERNELS``: the RK4 step of that mode written out as straight-line code, generated
by :mod:`crane_plant_fmu.rk4`, bit for bit RK4 over ``dynamics.accelerations``
(``tests/plant/test_rk4.py``).  A kernel changes nothing: when a stuck drive breaks away it
returns the decision (``dynamics.Breakaway``), which the model applies before it asks the
kernel of the new mode.
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass
from typing import Any, Callable

from cranefmi.errors import ModelError
from cranefmi.rig import RigParameters
from cranefmi.variables import TableParameters

from .dynamics import Breakaway, Mode, Stiction, accelerations, stop
from .rk4_modes import KERNELS
from .variables import VARIABLES

_sin, _cos, _floor, _isfinite, _copysign = math.sin, math.cos, math.floor, math.isfinite, math.copysign
_HALF_PI = 0.5 * math.pi

#: largest number of stick/slip events handled inside one sub-step
MAX_EVENTS_PER_SUBSTEP = 8
#: largest number of RK4 sub-steps of one doStep (an absurd step size is refused, not run for hours)
MAX_SUBSTEPS_PER_STEP = 1_000_000


class PlantError(ModelError):
    """The plant cannot continue (invalid parameters or the state left the valid region)."""


@dataclass
class PlantParameters(RigParameters, TableParameters):
    """Physical parameters of the rig; defaults are the paper's (see ``variables.py``).

    Per axis i in {x, y, l}: ``J_ei`` [kg.m], ``B_ei`` [kg.m/s], ``r_gi`` [-], ``R_pi`` [m],
    ``K_ei`` [N.m/V], ``alpha1_i``, ``alpha2_i`` [N.m]; load ``m`` [kg], ``g`` [m/s^2], drive
    limit ``u_max`` [V], ``encoder_ppr``, ``friction`` switch, ``max_substep`` [s] and the
    initial state ``x0, y0, l0`` [m], ``theta_x0, theta_y0`` [rad], ``omega_x0, omega_y0``
    [rad/s], ``v_l0`` [m/s]; ``l_hook`` [m], the distance from the rope's end to the load's
    centre of mass (0 in the paper).
    """

    encoder_ppr: int
    friction: bool
    max_substep: float
    x0: float
    y0: float
    l0: float
    theta_x0: float
    theta_y0: float
    omega_x0: float
    omega_y0: float
    v_l0: float
    encoder_noise: float = 0.0
    noise_seed: int = 0
    sensor_fault: int = 0
    sensor_fault_start: float = 0.0
    sensor_fault_end: float = 0.0
    l_hook: float = 0.0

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
    rad/s]: ``l`` is the rope length; the pendulum length is ``l + l_hook``.
    ``direction[i]`` of drive i is +1 or -1 while it slides (it selects alpha1 or -alpha2 of
    eq. 15) and 0 while it sticks; a stuck drive's velocity is exactly +0.0 (the kernel of its
    mode, ``rk4_modes``, leaves it and the drive's coordinate as they are).  ``_mode`` is the
    current :class:`~crane_plant_fmu.dynamics.Mode`, ``_kernel`` its RK4 step.
    """

    def __init__(self, params: PlantParameters):
        self.p = params
        p = params
        self.m, self.g = float(p.m), float(p.g)
        self.l_hook = float(p.l_hook)
        if not (_isfinite(self.l_hook) and self.l_hook >= 0.0):
            raise PlantError(f"l_hook = {self.l_hook!r} m is not a finite number >= 0")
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
        # sliding friction per drive ratio, f_cf/r_i of eq. 15 moving positive and negative [N]
        friction_pos = tuple(self.alpha1[i] / self.r[i] for i in range(3))
        friction_neg = tuple(-self.alpha2[i] / self.r[i] for i in range(3))
        self._friction = (*friction_pos, *friction_neg)
        (rx, ry, rl), (a1x, a1y, a1l), (a2x, a2y, a2l) = self.r, self.alpha1, self.alpha2
        self._stiction = Stiction(rx, ry, rl, a1x, a1y, a1l, a2x, a2y, a2l)      # what breakaway compares with
        self.friction = bool(p.friction)
        self.u_max = float(p.u_max)
        self._energy = (self.l_hook, *self.mass, self.m, self.g)    # what outputs() reads
        two_pi = 2.0 * math.pi
        self.resolution = (two_pi * p.R_px / p.encoder_ppr, two_pi * p.R_py / p.encoder_ppr,
                           two_pi * p.R_pl / p.encoder_ppr, two_pi / p.encoder_ppr, two_pi / p.encoder_ppr)
        self.s: tuple = (float(p.x0), float(p.y0), float(p.l0), float(p.theta_x0), float(p.theta_y0),
                         0.0, 0.0, float(p.v_l0), float(p.omega_x0), float(p.omega_y0))
        self.origin = self.s[:5]   # incremental encoders count from the initial state
        self._encoders = (*self.origin, *self.resolution)
        self._counted: tuple = (None, None, None, 0.0, 0.0, 0.0)   # (x, y, l) last counted, and their readings
        self.check_state(0.0)
        self.time = 0.0
        #: (state, sin theta_x, cos theta_x, sin theta_y, cos theta_y) of the last state whose
        #: outputs were computed: the first Runge-Kutta stage from it needs the same terms
        self._trig: tuple = (None, 0.0, 1.0, 0.0, 1.0)
        # step size of the last step and its sub-steps (n, h/n): a master repeats the same h
        self._h, self._substeps = math.nan, (1, math.nan)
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
        if self.friction and v0[2] == 0.0:      # a stuck drive's velocity is +0.0 (v_l0 = -0.0 too)
            self.s = (*self.s[:7], 0.0, *self.s[8:])
        self.u = (0.0, 0.0, 0.0)
        self.f_wind = (0.0, 0.0)
        self._wind = False
        self.events = 0
        self._set_mode()

    # -- inputs and mode -------------------------------------------------------------------
    def set_inputs(self, u_x: float, u_y: float, u_l: float, f_wind_x: float = 0.0, f_wind_y: float = 0.0) -> None:
        """Hold armature voltages [V] (clipped to +-u_max) and wind forces [N] over the next step."""
        um = self.u_max
        # min(max(u, -um), um), NaN passing through as it does there
        self.u = (um if u_x > um else -um if u_x < -um else u_x,
                  um if u_y > um else -um if u_y < -um else u_y,
                  um if u_l > um else -um if u_l < -um else u_l)
        self.f_wind = fwx, fwy = float(f_wind_x), float(f_wind_y)
        # no wind means both forces +0.0: the step of that mode leaves the wind terms out
        # (exact zeros there, see crane_plant_fmu.rk4); a -0.0 takes the full formula
        wind = not (fwx == 0.0 and fwy == 0.0 and _copysign(1.0, fwx) > 0.0 and _copysign(1.0, fwy) > 0.0)
        if wind is not self._wind:
            self._wind = wind
            self._set_mode()

    def _set_mode(self):
        """Build the record of the stick/slip and wind mode (:class:`~crane_plant_fmu.dynamics.Mode`)
        and pick its kernel (:mod:`crane_plant_fmu.rk4`)."""
        dx, dy, dl = self.direction
        self._kernel: Callable[..., Any] = KERNELS[self._wind, dx != 0, dy != 0, dl != 0]
        (kx, ky, kl), (bx, by, bl), (ix, iy, il) = self.gain, self.damp, self.inv_mass
        px, py, pl, nx, ny, nl = self._friction
        self._mode = Mode(m=self.m, g=self.g, l_hook=self.l_hook, kx=kx, ky=ky, kl=kl,
                          cx=px if dx > 0 else nx if dx < 0 else 0.0,
                          cy=py if dy > 0 else ny if dy < 0 else 0.0,
                          cl=pl if dl > 0 else nl if dl < 0 else 0.0,
                          bx=bx, by=by, bl=bl, ix=ix if dx else 0.0, iy=iy if dy else 0.0, il=il if dl else 0.0,
                          wind=self._wind, direction=(dx, dy, dl), stiction=self._stiction)

    def _release(self, decision: Breakaway) -> None:
        """Apply a kernel's decision: the stuck drive slides in the direction it breaks away."""
        self.direction[decision.axis] = decision.sign
        self._set_mode()

    # -- dynamics ---------------------------------------------------------------------------------
    def derivatives(self, s: tuple) -> tuple:
        """Time derivative of the state in the current mode (10-tuple; ``dynamics.accelerations``)."""
        x, y, l, tx, ty, vx, vy, vl, wx, wy = s
        ax, ay, al, ddx, ddy, _ = accelerations(self._mode, self.u, self.f_wind, l + self.l_hook, tx, ty, vx, vy, vl,
                                                wx, wy)
        return (vx, vy, vl, wx, wy, ax, ay, al, ddx, ddy)

    def _rk4(self, s, h, release=False):
        """One classical Runge-Kutta step of size h [s] from state ``s`` in the current mode.

        ``release``: first release every stuck drive whose holding torque at ``s`` exceeds its
        static friction (each release changes the mode, and what the others have to hold);
        the step is then taken in the final mode.  The step is the kernel of the mode
        (``rk4_modes.py``): RK4 over ``dynamics.accelerations``, operation for operation.
        """
        while True:
            new, decision = self._kernel(self._mode, self.u, self.f_wind, s, h, self._trig, release)
            if decision is None:
                return new
            self._release(decision)

    # -- stick / slip -----------------------------------------------------------------------------
    def _stop(self, i):
        """Bring sliding drive i to rest (``dynamics.stop``, a constraint impulse) and mark it stuck."""
        self.s = stop(self._mode, self.s, i)
        self.direction[i] = 0
        self._set_mode()
        self.events += 1

    def _advance(self, h):
        """Integrate over h [s] in one sub-step, splitting it at every stop of a sliding drive."""
        if not self.friction:
            self.s = self._kernel(self._mode, self.u, self.f_wind, self.s, h, self._trig)[0]
            return
        direction = self.direction
        remaining = h
        s, u, fw = self.s, self.u, self.f_wind
        for _ in range(MAX_EVENTS_PER_SUBSTEP):
            new, decision = self._kernel(self._mode, u, fw, s, remaining, self._trig, True)
            while decision is not None:     # a stuck drive breaks away first: the mode changes
                self._release(decision)
                new, decision = self._kernel(self._mode, u, fw, s, remaining, self._trig, True)
            # no sliding drive reversed: the whole (rest of the) sub-step stands
            dx, dy, dl = direction
            _, _, _, _, _, vx, vy, vl, _, _ = new
            if not ((dx > 0 and vx < 0.0) or (dx < 0 and vx > 0.0) or (dy > 0 and vy < 0.0)
                    or (dy < 0 and vy > 0.0) or (dl > 0 and vl < 0.0) or (dl < 0 and vl > 0.0)):
                self.s = new
                return
            hit, frac = -1, 1.0
            for i in range(3):
                d = direction[i]
                if d != 0 and d * new[5 + i] < 0.0:
                    v0 = d * s[5 + i]
                    f = v0 / (v0 - d * new[5 + i]) if v0 > 0.0 else 0.0
                    if f < frac:
                        hit, frac = i, f
            if hit < 0:             # a reversal too small to move the split point below 1
                self.s = new
                return
            # secant refinement of the moment the drive's velocity reaches zero
            d = direction[hit]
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
            s = self.s
        # too many events in one sub-step: accept the remainder without splitting further
        self.s = self._rk4(self.s, remaining)

    def _set_step_size(self, h: float):
        """Check h [s] and split it into the sub-steps of at most ``max_substep``."""
        if not (_isfinite(h) and h > 0.0):
            raise PlantError(f"step size h = {h!r} s is not a finite number > 0")
        ratio = h / self.p.max_substep
        if not ratio <= MAX_SUBSTEPS_PER_STEP:
            raise PlantError(f"step size h = {h!r} s would take {ratio:.6g} RK4 sub-steps of at most "
                             f"max_substep = {self.p.max_substep!r} s; at most {MAX_SUBSTEPS_PER_STEP} per doStep")
        n = max(1, int(math.ceil(ratio - 1e-9)))
        self._h, self._substeps = h, (n, h / n)

    def step(self, h: float, t: float | None = None) -> None:
        """Advance the plant by one communication step h [s] with the inputs held.

        ``t`` is the communication point the step starts from (the importer's time); without it
        the plant counts its own time.
        """
        if h != self._h:            # NaN never equals the last size: it is checked (and refused)
            self._set_step_size(h)
        n, hs = self._substeps
        try:
            if n == 1:
                self._advance(hs)
            else:
                for _ in range(n):
                    self._advance(hs)
        except (ValueError, ArithmeticError) as err:
            # sin/cos of an infinite angle, a division by l = 0 within a stage: the state has
            # left the floats (or the valid region) before check_state could see it
            raise PlantError(f"state is no longer finite in the step from t = {self.time:.6g} s "
                             f"(h = {h!r} s): {type(err).__name__}: {err}") from None
        self.time = (self.time if t is None else t) + h
        s = self.s
        total = sum(s)
        if not (total - total == 0.0 and s[2] > 0.0 and -_HALF_PI < s[3] < _HALF_PI and -_HALF_PI < s[4] < _HALF_PI):
            self.check_state(self.time)     # the reason, as an exception
        if self.noise_sigma > 0.0:
            gauss, sigma = self._rng.gauss, self.noise_sigma
            self._noise = (gauss(0.0, sigma), gauss(0.0, sigma), gauss(0.0, sigma), gauss(0.0, sigma),
                           gauss(0.0, sigma))
        self._readings = self._measure()

    # -- checks and outputs ---------------------------------------------------------------------
    def check_state(self, t: float) -> None:
        """Raise PlantError when the state leaves l > 0, |theta| < pi/2 or is not finite."""
        s = self.s
        total = sum(s)
        if total - total != 0.0:          # NaN or inf anywhere makes the sum NaN or inf
            raise PlantError(f"state is no longer finite at t = {t:.6g} s: {s}")
        if s[2] <= 0.0:
            raise PlantError(f"rope length l = {s[2]:.6g} m left the valid region l > 0 at t = {t:.6g} s")
        for name, angle in (("theta_x", s[3]), ("theta_y", s[4])):
            if abs(angle) >= _HALF_PI:
                raise PlantError(f"swing angle {name} = {angle:.6g} rad left the valid region "
                                 f"|{name}| < pi/2 at t = {t:.6g} s")

    def energy(self, s: tuple | None = None) -> float:
        """Total energy [J]: sum (J_ei/r_i) d_i'^2/2 + m |p'|^2/2 + m g p_z (p the load's centre of mass)."""
        return self.outputs(s)[-1]

    def measurements(self, s: tuple | None = None) -> tuple:
        """Encoder readings (x, y, l, theta_x, theta_y): counts since start times resolution."""
        return self.outputs(s)[:5]

    def set_time(self, t: float) -> None:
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

    def _quantize(self, s, noise=None):
        """Encoder readings of state ``s``: whole counts since the initial state (incremental
        encoders; the count error ``noise`` added before rounding) times the resolution
        2.pi.R_p/ppr or 2.pi/ppr.  The hoist's encoder counts the rope length l."""
        x, y, l, tx, ty, _, _, _, _, _ = s
        ox, oy, ol, otx, oty, rx, ry, rl, rtx, rty = self._encoders
        if noise is None:       # adding no noise, the same values: (c + 0.0) + 0.5 == c + 0.5
            return (ox + rx * _floor((x - ox) / rx + 0.5), oy + ry * _floor((y - oy) / ry + 0.5),
                    ol + rl * _floor((l - ol) / rl + 0.5), otx + rtx * _floor((tx - otx) / rtx + 0.5),
                    oty + rty * _floor((ty - oty) / rty + 0.5))
        nx, ny, nl, ntx, nty = noise
        return (ox + rx * _floor((x - ox) / rx + nx + 0.5), oy + ry * _floor((y - oy) / ry + ny + 0.5),
                ol + rl * _floor((l - ol) / rl + nl + 0.5), otx + rtx * _floor((tx - otx) / rtx + ntx + 0.5),
                oty + rty * _floor((ty - oty) / rty + nty + 0.5))

    def _measure(self):
        """Readings of the current state with noise and faults; called once per step."""
        if self.noise_sigma > 0.0 or self.fault[0]:
            readings = self._quantize(self.s, self._noise if self.noise_sigma > 0.0 else None)
            return self._faulty(readings) if self.fault[0] else readings
        # _quantize(self.s), written out; a stuck drive's coordinate is the very float object of
        # the last reading (the step leaves it as it is), and so is its count
        x, y, l, tx, ty, _, _, _, _, _ = self.s
        ox, oy, ol, otx, oty, rx, ry, rl, rtx, rty = self._encoders
        last_x, last_y, last_l, cx, cy, cl = self._counted
        if x is not last_x:
            cx = ox + rx * _floor((x - ox) / rx + 0.5)
        if y is not last_y:
            cy = oy + ry * _floor((y - oy) / ry + 0.5)
        if l is not last_l:
            cl = ol + rl * _floor((l - ol) / rl + 0.5)
        self._counted = (x, y, l, cx, cy, cl)
        return cx, cy, cl, otx + rtx * _floor((tx - otx) / rtx + 0.5), oty + rty * _floor((ty - oty) / rty + 0.5)

    def outputs(self, s: tuple | None = None) -> tuple:
        """All outputs in the order of ``variables.OUTPUTS`` (readings: those of the last step).

        The load's position, velocity and energy are those of its centre of mass, at the
        pendulum length L = l + l_hook.
        """
        if s is None:
            s, readings = self.s, self._readings
        else:
            readings = self._quantize(s)
        x, y, l, tx, ty, vx, vy, vl, wx, wy = s
        lh, mx, my, ml, m, g = self._energy
        L = l + lh
        Sx = _sin(tx)
        Cx = _cos(tx)
        Sy = _sin(ty)
        Cy = _cos(ty)
        self._trig = (s, Sx, Cx, Sy, Cy)
        # load velocity p' = J_p q' (products shared, left to right as written in full)
        LSx, LCx = L * Sx, L * Cx
        LSxCy, LCxCy = LSx * Cy, LCx * Cy
        px = vx + vl * Sx * Cy + LCxCy * wx - LSx * Sy * wy         # L Cx Cy wx - L Sx Sy wy
        py = vy + vl * Sy + L * Cy * wy
        pz = -vl * Cx * Cy + LSxCy * wx + LCx * Sy * wy             # L Sx Cy wx + L Cx Sy wy
        energy = (0.5 * (mx * vx * vx + my * vy * vy + ml * vl * vl)
                  + 0.5 * m * (px * px + py * py + pz * pz) - m * g * L * Cx * Cy)
        r0, r1, r2, r3, r4 = readings
        return (r0, r1, r2, r3, r4,
                x, vx, y, vy, l, vl, tx, wx, ty, wy,
                x + LSxCy, y + L * Sy, -LCxCy, energy)            # -L Cx Cy == -(L Cx Cy)
