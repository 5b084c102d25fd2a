"""CASPR robot models (Cable-robot Analysis and Simulation Platform for Research).

A CASPR model (MATLAB) is a pair ``NAME_cables.xml`` + ``NAME_bodies.xml``; pass either file or the folder
holding them. Read: the single rigid link of ``bodies_system/links`` (mass, centre of
mass ``com_location``, joint ``SPATIAL_EULER_XYZ`` with ``q_initial`` as the home pose),
and the default ``cable_set`` of ``cables`` (``force_min``/``force_max``; attachment on
link 0 = base anchor in the world frame, link 1 = platform anchor in the platform frame,
relative to the joint, or to the centre of mass when ``attachment_reference="com"``).
CASPR cables are ideal: massless, inextensible. **Pose convention:** CASPR's
``SPATIAL_EULER_XYZ`` joint uses ``q = [x, y, z, a, b, c]`` with ``R = Rx(a) Ry(b)
Rz(c)`` (Euler x-y'-z''); parakin's pose is ``R = Rz(α) Ry(β) Rx(γ)``.
:func:`caspr_pose` converts (the bundled models have zero home angles, so this only
matters for user poses).

Units: both formats are SI (m, kg, N). g = 9.80665 m/s².
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import RobotFileError
from ._xml import _attr, _child, _err, _floats, parse_xml


def _rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def caspr_pose(q) -> np.ndarray:
    """Convert a CASPR ``SPATIAL_EULER_XYZ`` pose ``[x, y, z, a, b, c]``
    (``R = Rx(a) Ry(b) Rz(c)``) into a parakin pose ``[x, y, z, α, β, γ]``
    (``R = Rz(α) Ry(β) Rx(γ)``, CONVENTIONS.md). At β = ±π/2 (gimbal lock) γ is set to 0."""
    q = np.asarray(q, dtype=float)
    if q.shape != (6,):
        raise ValueError(f"caspr_pose: expected shape (6,), got {q.shape}")
    R = _rot_x(q[3]) @ _rot_y(q[4]) @ _rot_z(q[5])
    # R = Rz(α) Ry(β) Rx(γ): R[2,0] = −sin β, R[1,0]/R[0,0] = tan α, R[2,1]/R[2,2] = tan γ
    beta = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    if abs(math.cos(beta)) > 1e-12:
        alpha = math.atan2(R[1, 0], R[0, 0])
        gamma = math.atan2(R[2, 1], R[2, 2])
    else:
        alpha = math.atan2(-R[0, 1], R[1, 1])
        gamma = 0.0
    return np.array([q[0], q[1], q[2], alpha, beta, gamma])


def _caspr_files(path: Path):
    if path.is_dir():
        cables = sorted(path.glob("*_cables.xml"))
        bodies = sorted(path.glob("*_bodies.xml"))
        if len(cables) != 1 or len(bodies) != 1:
            raise RobotFileError(f"{path}: expected exactly one *_cables.xml and one *_bodies.xml, found "
                                 f"{[c.name for c in cables]} and {[b.name for b in bodies]}",
                                 path=str(path), key=None, expected="a CASPR model folder")
        return cables[0], bodies[0]
    name = path.name
    if name.endswith("_cables.xml"):
        other = path.with_name(name[: -len("_cables.xml")] + "_bodies.xml")
        pair = (path, other)
    elif name.endswith("_bodies.xml"):
        other = path.with_name(name[: -len("_bodies.xml")] + "_cables.xml")
        pair = (other, path)
    else:
        raise RobotFileError(f"{path}: not a CASPR file name", path=str(path), key=None,
                             expected="NAME_cables.xml or NAME_bodies.xml")
    if not other.exists():
        raise RobotFileError(f"{path}: the matching CASPR file {other.name} is missing", path=str(other),
                             key=None, expected="NAME_cables.xml and NAME_bodies.xml side by side")
    return pair


def read_caspr(path) -> tuple[Path, dict]:
    """Read a CASPR model (either file of the pair, or its folder): ``(cables file,
    CableRobot keyword arguments)`` (see the module docstring)."""
    cpath, bpath = _caspr_files(Path(path))
    broot = parse_xml(bpath)
    if broot.tag != "bodies_system":
        raise _err(bpath, "root element", "<bodies_system>", broot.tag)
    links = _child(bpath, broot, "links", "bodies_system")
    rigid = links.findall("link_rigid")
    if len(rigid) != 1:
        raise _err(bpath, "bodies_system/links/link_rigid", "exactly one rigid link (single-platform robot)", len(rigid))
    link = rigid[0]
    key = "bodies_system/links/link_rigid"
    joint = _child(bpath, link, "joint", key)
    jtype = joint.get("type")
    if jtype != "SPATIAL_EULER_XYZ":
        raise _err(bpath, f"{key}/joint@type", "SPATIAL_EULER_XYZ", jtype)
    q0 = _floats(bpath, f"{key}/joint@q_initial", joint.get("q_initial", "0 0 0 0 0 0"), 6)
    phys = _child(bpath, link, "physical", key)
    mass = _floats(bpath, f"{key}/physical/mass", _child(bpath, phys, "mass", f"{key}/physical").text, 1)[0]
    com = _floats(bpath, f"{key}/physical/com_location", _child(bpath, phys, "com_location", f"{key}/physical").text, 3)
    name = link.get("name") or bpath.stem[: -len("_bodies")]

    croot = parse_xml(cpath)
    if croot.tag != "cables":
        raise _err(cpath, "root element", "<cables>", croot.tag)
    sets = croot.findall("cable_set")
    want = croot.get("default_cable_set")
    chosen = [s for s in sets if s.get("id") == want] if want else sets[:1]
    if not chosen:
        raise _err(cpath, "cables@default_cable_set", f"the id of a <cable_set> (have {[s.get('id') for s in sets]})", want)
    cset = chosen[0]
    base, plat, fmin, fmax = [], [], [], []
    cables = [c for c in cset if c.tag.startswith("cable_")]
    for k, c in enumerate(cables):
        ck = f"cable_set[{cset.get('id')}]/{c.tag}[{k + 1}]"
        props = _child(cpath, c, "properties", ck)
        lo = _floats(cpath, f"{ck}/properties/force_min", _child(cpath, props, "force_min", f"{ck}/properties").text, 1)[0]
        hi = _floats(cpath, f"{ck}/properties/force_max", _child(cpath, props, "force_max", f"{ck}/properties").text, 1)[0]
        att = _child(cpath, c, "attachments", ck).findall("attachment")
        by_link = {}
        for a in att:
            ln = (a.findtext("link") or "").strip()
            by_link[ln] = _floats(cpath, f"{ck}/attachments/attachment[link={ln}]/location", a.findtext("location"), 3)
        if set(by_link) != {"0", "1"}:
            raise _err(cpath, f"{ck}/attachments", "two attachments, on link 0 (base) and link 1 (platform)",
                       sorted(by_link))
        ref = c.get("attachment_reference", "joint")
        if ref not in ("joint", "com"):
            raise _err(cpath, f"{ck}@attachment_reference", "'joint' or 'com'", ref)
        p = np.array(by_link["1"]) + (np.array(com) if ref == "com" else 0.0)
        base.append(by_link["0"])
        plat.append(p.tolist())
        fmin.append(lo)
        fmax.append(hi)
    if not cables:
        raise _err(cpath, f"cable_set[{cset.get('id')}]", "at least 6 <cable_*> elements", 0)
    return cpath, dict(base=base, platform=plat, mass=mass, com=com, cable_mass=0.0, ea=None,
                       f_min=fmin, f_max=fmax, name=f"{name} (CASPR)", home=caspr_pose(q0))


__all__ = ["read_caspr", "caspr_pose"]
