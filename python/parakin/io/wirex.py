"""WireX robot files (``.wcrfx``, A. Pott's WireLib/WireX).

``robot/geometry/chain`` gives the base
anchor (``base`` x, y, z; the winch orientation a11..a33 is not needed for straight
cables) and platform anchor (``platform`` x, y, z); ``robot/platform`` gives ``mass``
and ``centerofgravity``; the top-level ``cable`` gives ``weight`` (kg/m → cable mass per
length), ``elasticity`` E (Pa) and ``radius`` r (m) → ``EA = E π r²`` (absent E →
inextensible), ``minimum_load`` → f_min; f_max is the ``f_max`` of the ``winch/cable``
matching the chain's ``winchtype`` (the only winch when the names do not match), or the
cable's ``breaking_load`` when no positive winch limit is given, else ∞. WireX files
carry no home pose: the home is the centroid of the base anchors, lowered by half their
horizontal radius when all anchors lie near one height (a neutral pose, R = I).

Units: both formats are SI (m, kg, N). g = 9.80665 m/s².
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ._xml import _attr, _child, _err, parse_xml


def read_wirex(path) -> tuple[Path, dict]:
    """Read a WireX ``.wcrfx`` robot file: ``(path, CableRobot keyword arguments)`` (see
    the module docstring)."""
    path = Path(path)
    root = parse_xml(path)
    if root.tag != "models":
        raise _err(path, "root element", "<models>", root.tag)
    robot = _child(path, root, "robot", "models")
    geom = _child(path, robot, "geometry", "models/robot")
    chains = geom.findall("chain")
    base, plat, winchtypes = [], [], []
    for k, ch in enumerate(chains):
        ck = f"models/robot/geometry/chain[{ch.get('id', k + 1)}]"
        b = _child(path, ch, "base", ck)
        p = _child(path, ch, "platform", ck)
        base.append([_attr(path, b, a, f"{ck}/base") for a in "xyz"])
        plat.append([_attr(path, p, a, f"{ck}/platform") for a in "xyz"])
        winchtypes.append(ch.get("winchtype"))
    if len(chains) < 6:
        raise _err(path, "models/robot/geometry/chain", "at least 6 chains (parakin analyses spatial robots)",
                   len(chains))
    pl = _child(path, robot, "platform", "models/robot")
    mass = _attr(path, pl, "mass", "models/robot/platform")
    cg = pl.find("centerofgravity")
    com = [0.0, 0.0, 0.0] if cg is None else [_attr(path, cg, a, "models/robot/platform/centerofgravity", default=0.0)
                                              for a in "xyz"]
    cab = root.find("cable")
    weight, ea, fmin_c, brk = 0.0, None, 0.0, None
    if cab is not None:
        ck = "models/cable"
        weight = _attr(path, cab, "weight", ck, default=0.0)
        fmin_c = _attr(path, cab, "minimum_load", ck, default=0.0)
        brk = _attr(path, cab, "breaking_load", ck, required=False)
        E = _attr(path, cab, "elasticity", ck, required=False)
        r = _attr(path, cab, "radius", ck, required=False)
        if E is not None and E > 0:
            if r is None or r <= 0:
                raise _err(path, f"{ck}@radius", "a positive radius (m) to turn the elasticity into EA", r)
            ea = E * math.pi * r * r
    winches = {}
    for w in root.findall("winch"):
        wc = w.find("cable")
        if wc is not None:
            winches[w.get("name")] = _attr(path, wc, "f_max", f"models/winch[{w.get('name')}]/cable", default=0.0)
    fmax = []
    for wt in winchtypes:
        lim = winches.get(wt)
        if lim is None and len(winches) == 1:
            lim = next(iter(winches.values()))
        if lim is not None and lim > 0:
            fmax.append(lim)
        elif brk is not None and brk > 0:
            fmax.append(brk)
        else:
            fmax.append(np.inf)
    A = np.array(base)
    c = A.mean(axis=0)
    rad = float(np.max(np.linalg.norm(A[:, :2] - c[:2], axis=1)))
    zspread = float(np.ptp(A[:, 2]))
    home_z = c[2] if zspread > 0.25 * rad else c[2] - 0.5 * rad
    home = [c[0], c[1], home_z, 0.0, 0.0, 0.0]
    return path, dict(base=base, platform=plat, mass=mass, com=com, cable_mass=weight, ea=ea,
                      f_min=fmin_c, f_max=fmax, name=f"{robot.get('name') or path.stem} (WireX)", home=home)


__all__ = ["read_wirex"]
