r"""Generator of the plant's fast kernels: the Runge-Kutta step written out once per mode.

The readable statement of the plant's laws is :mod:`crane_plant_fmu.dynamics`:
:func:`~crane_plant_fmu.dynamics.accelerations` and
:func:`~crane_plant_fmu.dynamics.breakaway`.  One doStep of the plant is one classical RK4 step
over them: four evaluations of the accelerations.  In CPython each floating-point operation
is an interpreted instruction with a new float object, so the step costs what its operations
cost, and the only way to make it cheaper without changing a single result is to execute
fewer of them.  The step that runs is therefore straight-line code, one *kernel* per mode,
written into ``rk4_modes.py`` by this module:

* wind or none on the load, and each of the three drives sliding or stuck (16 modes);
* the fields of the mode record (:class:`~crane_plant_fmu.dynamics.Mode`) that the mode uses
  read into local variables once per step, and its drive forces (``Mode.drive_forces``)
  worked out from the voltages; the four stages unrolled, the sines and cosines evaluated
  once per stage (at the start of the step, those the outputs of the previous step computed,
  passed in as ``trig``);
* every operation of ``accelerations`` in the same order, except the terms that are exact
  zeros in the mode, which are left out:

  - no wind (both forces +0.0): :math:`m T + w_1 \cdot 0 + S_y \cdot 0 = m T` exactly
    (:math:`m T > 0`), and the wind terms of (4)-(5), :math:`(C_x \cdot 0)/m` and
    :math:`(C_y \cdot 0 - S_x S_y \cdot 0)/m`, are +0.0 (:math:`C_x, C_y > 0`);
  - a stuck drive i (:math:`r_i/J_{ei} = 0`, velocity +0.0): :math:`e_i, q_i` and its
    acceleration are signed zeros, so each sum they enter (the tension's numerator and
    denominator, the swing equations) keeps its other terms' value, and the Coriolis terms
    of the hoist's velocity, :math:`2 C_y \dot l \dot\theta_x` and
    :math:`2 \dot l \dot\theta_y`, are zeros too; its velocity stays +0.0 and its coordinate
    unchanged, as the full formula gives them.

  A signed zero can only end in the sign of a result that is itself zero, never in a value,
  and the state (every velocity of a stuck drive +0.0) comes out bit for bit the same;
* with ``release``, the breakaway rule of ``breakaway`` on the tension of the first stage
  (the state the step starts from): a kernel does not change the mode itself, it returns the
  decision, and the model applies it and asks the kernel of the new mode.

A kernel is ``kernel(mode, u, fw, s, h, trig, release=False) -> (state, None)`` or, when a
stuck drive breaks away, ``(None, Breakaway(axis, sign))``: ``u`` the voltages [V], ``fw`` the
wind [N], ``s`` the state, ``h`` the step [s].  ``tests/plant/test_rk4.py`` checks every
kernel against RK4 over ``accelerations`` and against ``breakaway``, float for float, signs of
zero included.  ``rk4_modes.py`` is a plain module (nothing is compiled at run time);
``python -m crane_plant_fmu.rk4`` rewrites it after a change here, and a test fails while it is
out of date.  The model picks the kernel of its mode from ``rk4_modes.KERNELS``.
"""
from __future__ import annotations

from pathlib import Path

_AXES = ("x", "y", "l")


def _stage_state(k: int, sliding: tuple) -> tuple[tuple[str, ...], list[str]]:
    """Names of stage ``k``'s (L, tx, ty, vx, vy, vl, wx, wy), and the lines computing them and the trig."""
    sx, sy, sl = sliding
    if k == 1:
        return (("L", "tx", "ty", "vx", "vy", "vl", "wx", "wy"),
                ["trig_of, Sx, Cx, Sy, Cy = trig",
                 "if trig_of is not s:",
                 "    Sx = sin(tx)", "    Cx = cos(tx)", "    Sy = sin(ty)", "    Cy = cos(ty)"])
    p, c = k - 1, ("h2" if k < 4 else "h")
    pv = (lambda n: n) if p == 1 else (lambda n: f"{n}{p}")
    L = f"L{k}" if sl else "L"
    tx, ty, vx, vy, vl, wx, wy = (f"{n}{k}" for n in ("tx", "ty", "vx", "vy", "vl", "wx", "wy"))
    out = [line for line, on in ((f"{vx} = vx + {c} * ax{p}", sx), (f"{vy} = vy + {c} * ay{p}", sy),
                                 (f"{vl} = vl + {c} * al{p}", sl)) if on]
    out += [f"{wx} = wx + {c} * atx{p}", f"{wy} = wy + {c} * aty{p}"]
    if sl:
        out.append(f"{L} = L + {c} * {pv('vl')}")
    out += [f"{tx} = tx + {c} * {pv('wx')}", f"{ty} = ty + {c} * {pv('wy')}",
            f"Sx = sin({tx})", f"Cx = cos({tx})", f"Sy = sin({ty})", f"Cy = cos({ty})"]
    return (L, tx, ty, vx, vy, vl, wx, wy), out


def _swing(k: int, wind: bool, sliding: tuple, L: str, vl: str, wx: str, wy: str) -> list[str]:
    """Lines of the swing equations (4), (5) solved for stage ``k``'s ``atx{k}``, ``aty{k}``."""
    sx, sy, sl = sliding
    out = ["SxSy = Sx * Sy"] if wind or sx else []
    out.append(f"LCy = {L} * Cy")
    # swing equations (4), (5):  L.Cy.tx'' + Cx.x'' = rho_x ;  L.ty'' + Cy.y'' - Sx.Sy.x'' = rho_y
    if sl:
        coriolis_x = f"2.0 * Cy * {vl} * {wx} - 2.0 * {L} * Sy * {wx} * {wy} + g * Sx"
        coriolis_y = f"2.0 * {vl} * {wy} + LCy * Sy * {wx} * {wx} + gCx * Sy"
    else:               # (+-0 - a) + b == b - a and +-0 + a == a: the l' terms are zeros
        coriolis_x = f"g * Sx - 2.0 * {L} * Sy * {wx} * {wy}"
        coriolis_y = f"LCy * Sy * {wx} * {wx} + gCx * Sy"
    wind_x = "Cx * fwx / m" if wind else "0.0"
    wind_y = "(Cy * fwy - SxSy * fwx) / m" if wind else "0.0"
    out.append(f"atx{k} = ({wind_x} - ({coriolis_x})" + (f" - Cx * ax{k}" if sx else "") + ") / LCy")
    out.append(f"aty{k} = ({wind_y} - ({coriolis_y})" + (f" - Cy * ay{k}" if sy else "")
               + (f" + SxSy * ax{k}" if sx else "") + f") / {L}")
    return out


def _stage(k: int, wind: bool, sliding: tuple, release: bool) -> list[str]:
    """Lines of stage ``k`` (1-4): its state, its accelerations ``ax{k} ... aty{k}``."""
    sx, sy, sl = sliding
    (L, _, _, vx, vy, vl, wx, wy), out = _stage_state(k, sliding)
    out.append("w1 = Sx * Cy")
    if sx:
        out += [f"ex = ix * (fx - bx * {vx})", "q1 = ix * w1"]
    if sy:
        out += [f"ey = iy * (fy - by * {vy})", "q2 = iy * Sy"]
    if sl:
        out.append(f"el = il * (fl - bl * {vl})")
    out.append("gCx = g * Cx")
    out.append(f"mT = m * ({L} * (Cy * Cy * {wx} * {wx} + {wy} * {wy}) + gCx * Cy)")
    numerator = "(mT + w1 * fwx + Sy * fwy)" if wind else "mT"
    e_terms = [t for t, on in (("w1 * ex", sx), ("Sy * ey", sy), ("el", sl)) if on]
    q_terms = [t for t, on in (("w1 * q1", sx), ("Sy * q2", sy), ("il", sl)) if on]
    if e_terms:
        # m * (a + b): m * a alone when a is a name (not m * w1 * ex, which is (m * w1) * ex)
        e_sum, q_sum = (t[0] if len(t) == 1 and t[0].isidentifier() else f"({' + '.join(t)})" for t in (e_terms, q_terms))
        out.append(f"lam = ({numerator} - m * {e_sum}) / (1.0 + m * {q_sum})")
    else:               # every drive stuck: (n - m.(+-0)) / (1 + m.(+-0)) == n
        out.append(f"lam = {numerator}")
    if release and not all(sliding):
        out += _breakaway(sliding)
    out += [f"{a}{k} = {e} + lam * {q}" for a, e, q, on in (("ax", "ex", "q1", sx), ("ay", "ey", "q2", sy),
                                                           ("al", "el", "il", sl)) if on]
    return out + _swing(k, wind, sliding, L, vl, wx, wy)


def _breakaway(sliding: tuple) -> list[str]:
    """Lines of ``dynamics.breakaway``: the stuck drive furthest past its level, returned.

    The friction torque stuck drive i needs to stay still (velocity 0, no sliding friction in
    its drive term) is r_i (K_ei u_i / r_i + lambda w_i) with w = (Sx Cy, Sy, 1): the motor
    plus the rope's pull.  The kernel returns the decision (x, y, l on a tie) without taking
    the step: the model changes the mode and asks the kernel of the new one.
    """
    out = ["if release:",
           "    st = mode.stiction",
           "    best, excess, sign = -1, 0.0, 0"]
    for i, (axis, w) in enumerate(zip(_AXES, ("lam * w1", "lam * Sy", "lam"))):
        if sliding[i]:
            continue
        out += [f"    hold = st.r{axis} * (mode.k{axis} * u{axis} - mode.c{axis} + {w})",
                f"    if hold - st.a1{axis} > excess:",
                f"        best, excess, sign = {i}, hold - st.a1{axis}, 1",
                f"    elif -st.a2{axis} - hold > excess:",
                f"        best, excess, sign = {i}, -st.a2{axis} - hold, -1"]
    out += ["    if best >= 0:",
            "        return None, Breakaway(best, sign)"]
    return out


def source(wind: bool, sliding: tuple) -> str:
    """Python source of the RK4 step of one mode: ``wind``, ``sliding`` = (x, y, l) drives."""
    sx, sy, sl = sliding
    # the fields of the mode record that the mode reads, by name; the drive forces of the voltages
    body = ["m = mode.m", "g = mode.g", "ux, uy, ul = u"] + (["fwx, fwy = fw"] if wind else [])
    for axis, on in zip(_AXES, sliding):
        if on:
            body += [f"f{axis} = mode.k{axis} * u{axis} - mode.c{axis}", f"b{axis} = mode.b{axis}",
                     f"i{axis} = mode.i{axis}"]
    body += ["x, y, l, tx, ty, vx, vy, vl, wx, wy = s",
             "L = l + mode.l_hook",
             "h2 = 0.5 * h"]
    for k in range(1, 5):
        body.append(f"# -- stage {k}")
        body += _stage(k, wind, sliding, release=(k == 1))
    body.append("h6 = h / 6.0")

    def rk(base, d):
        return f"{base} + h6 * ({d[0]} + 2.0 * ({d[1]} + {d[2]}) + {d[3]})"

    def names(n):
        return [n] + [f"{n}{k}" for k in (2, 3, 4)]

    def accs(n):
        return [f"{n}{k}" for k in (1, 2, 3, 4)]

    new = [rk("x", names("vx")) if sx else "x", rk("y", names("vy")) if sy else "y",
           rk("l", names("vl")) if sl else "l", rk("tx", names("wx")), rk("ty", names("wy")),
           rk("vx", accs("ax")) if sx else "vx", rk("vy", accs("ay")) if sy else "vy",
           rk("vl", accs("al")) if sl else "vl", rk("wx", accs("atx")), rk("wy", accs("aty"))]
    body.append("return (" + ",\n        ".join(new) + "), None")
    name = _name(wind, sliding)
    return (f"def {name}(mode: Mode, u: tuple, fw: tuple, s: tuple, h: float, trig: tuple,\n"
            f"{' ' * (len(name) + 5)}release: bool = False) -> tuple[tuple | None, Breakaway | None]:\n"
            + "".join(f"    {line}\n" for line in body))


def _name(wind: bool, sliding: tuple) -> str:
    moving = "".join(a for a, on in zip(_AXES, sliding) if on) or "none"
    return f"rk4_{'wind' if wind else 'calm'}_sliding_{moving}"


#: the modes, in the order of rk4_modes.py: (wind, x sliding, y sliding, l sliding)
MODES = tuple((w, x, y, l) for w in (False, True) for x in (True, False) for y in (True, False) for l in (True, False))
TARGET = Path(__file__).with_name("rk4_modes.py")


#: the first line of ``rk4_modes.py``
GENERATED = "# GENERATED by python -m crane_plant_fmu.rk4 \u2014 do not edit"


def module_source() -> str:
    """The text of ``rk4_modes.py``: the 16 kernels and ``KERNELS``, their table."""
    head = (f"{GENERATED}\n"
            '"""Fast kernels: the plant\'s Runge-Kutta step for each stick/slip and wind mode.\n\n'
            "They replace RK4 over the readable statement of the laws, ``crane_plant_fmu.dynamics``\n"
            "(``accelerations``, ``breakaway``), operation for operation; ``tests/plant/test_rk4.py`` checks\n"
            "them bit for bit against it.  Written by the template of ``crane_plant_fmu/rk4.py``, which says\n"
            'what they are: do not edit, regenerate.\n"""\n'
            "from __future__ import annotations\n\n"
            "from math import cos, sin\n\n"
            "from .dynamics import Breakaway, Mode\n")
    functions = [source(mode[0], mode[1:]) for mode in MODES]
    table = ("\n#: (wind, x sliding, y sliding, l sliding) -> the kernel of that mode\n"
             "KERNELS = {\n" + "".join(f"    {mode!r}: {_name(mode[0], mode[1:])},\n" for mode in MODES) + "}\n")
    return head + "".join(f"\n\n{f}" for f in functions) + "\n" + table


def main() -> None:
    """Rewrite ``rk4_modes.py`` from the template."""
    TARGET.write_text(module_source())
    print(f"wrote {TARGET} ({len(MODES)} modes)")


if __name__ == "__main__":
    main()
