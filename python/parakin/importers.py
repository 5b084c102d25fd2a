"""Robot files from other toolkits: CASPR models and WireX ``.wcrfx`` files.

``load(path)`` is what :func:`parakin.load_robot` calls for non-TOML files:

* **CASPR** (Cable-robot Analysis and Simulation Platform for Research, MATLAB): a model
  is a pair ``NAME_cables.xml`` + ``NAME_bodies.xml``; pass either file or the folder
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
* **WireX** (``.wcrfx``, A. Pott's WireLib/WireX): ``robot/geometry/chain`` gives the base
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

**Safety.** Files are parsed with expat directly; any entity declaration (internal or
external, the "billion laughs" and XXE attacks), unparsed entity, external entity
reference or skipped (undeclared) entity is rejected, and the external DTD subset is never
read (the CASPR files carry ``<!DOCTYPE ... SYSTEM "...dtd">``, which is allowed and
ignored). Malformed or incomplete files raise :class:`parakin.errors.RobotFileError`
naming the file, the element/attribute and what was expected.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.parsers import expat

import numpy as np

from .errors import ModelError, RobotFileError

#: files larger than this are refused (robot files are a few kB)
MAX_BYTES = 20 * 1024 * 1024

__all__ = ["load", "load_caspr", "load_wirex", "parse_xml", "caspr_pose", "MAX_BYTES"]


class _Hostile(Exception):
    pass


def _err(path, key, expected, got=None):
    msg = f"{path}: {key}: expected {expected}"
    if got is not None:
        msg += f", got {got!r}"
    return RobotFileError(msg, path=str(path), key=key, expected=expected, field=key)


def parse_xml(path) -> ET.Element:
    """Parse an XML file safely (see the module docstring) into an ElementTree element."""
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise RobotFileError(f"{path}: cannot read ({exc})", path=str(path), key=None, expected="a readable file") from None
    if size > MAX_BYTES:
        raise _err(path, "file", f"at most {MAX_BYTES} bytes", size)
    data = path.read_bytes()
    tb = ET.TreeBuilder()
    p = expat.ParserCreate()
    p.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)

    def entity_decl(name, is_param, value, base, system_id, public_id, notation):
        raise _Hostile(f"entity declaration {name!r} (entities are not allowed in robot files)")

    def unparsed(name, *args):
        raise _Hostile(f"unparsed entity declaration {name!r}")

    def external(context, base, system_id, public_id):
        raise _Hostile(f"external entity reference {system_id!r} (never fetched)")

    def skipped(name, is_param):
        raise _Hostile(f"reference to undeclared entity {name!r}")

    p.EntityDeclHandler = entity_decl
    p.UnparsedEntityDeclHandler = unparsed
    p.ExternalEntityRefHandler = external
    p.SkippedEntityHandler = skipped
    p.StartElementHandler = lambda tag, attrs: tb.start(tag, attrs)
    p.EndElementHandler = lambda tag: tb.end(tag)
    p.CharacterDataHandler = tb.data
    try:
        p.Parse(data, True)
        root = tb.close()
    except _Hostile as exc:
        raise RobotFileError(f"{path}: rejected: {exc}", path=str(path), key="DOCTYPE",
                             expected="no entity declarations or references") from None
    except expat.ExpatError as exc:
        raise RobotFileError(f"{path}: malformed XML ({exc})", path=str(path), key=f"line {exc.lineno}",
                             expected="well-formed XML") from None
    except AssertionError:
        raise RobotFileError(f"{path}: malformed XML (unbalanced elements)", path=str(path), key=None,
                             expected="well-formed XML") from None
    return root


def _floats(path, key, text, n):
    if text is None:
        raise _err(path, key, f"{n} numbers")
    try:
        vals = [float(t) for t in text.replace(",", " ").split()]
    except ValueError:
        raise _err(path, key, f"{n} numbers", text.strip()) from None
    if len(vals) != n or not all(math.isfinite(v) for v in vals):
        raise _err(path, key, f"{n} finite numbers", text.strip())
    return vals


def _child(path, el, tag, key):
    c = el.find(tag)
    if c is None:
        raise _err(path, f"{key}/{tag}", "this element")
    return c


def _attr(path, el, name, key, *, default=None, required=True):
    v = el.get(name)
    if v is None:
        if required and default is None:
            raise _err(path, f"{key}@{name}", "a number")
        return default
    try:
        x = float(v)
    except ValueError:
        raise _err(path, f"{key}@{name}", "a number", v) from None
    if not math.isfinite(x):
        raise _err(path, f"{key}@{name}", "a finite number", v)
    return x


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


def _build(path, **kw):
    from .cable import CableRobot

    try:
        return CableRobot(**kw)
    except ModelError as exc:
        field = getattr(exc, "field", None)
        raise RobotFileError(f"{path}: invalid robot: {exc}", path=str(path), key=field,
                             expected="a valid cable robot (m >= 6 cables)") from None


# ---------------------------------------------------------------------------------------
# CASPR
# ---------------------------------------------------------------------------------------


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


def load_caspr(path):
    """Load a CASPR model (either file of the pair, or its folder) as a
    :class:`parakin.CableRobot` (see the module docstring)."""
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
    return _build(cpath, base=base, platform=plat, mass=mass, com=com, cable_mass=0.0, ea=None,
                  f_min=fmin, f_max=fmax, name=f"{name} (CASPR)", home=caspr_pose(q0))


# ---------------------------------------------------------------------------------------
# WireX
# ---------------------------------------------------------------------------------------


def load_wirex(path):
    """Load a WireX ``.wcrfx`` robot file as a :class:`parakin.CableRobot` (see the module
    docstring)."""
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
    return _build(path, base=base, platform=plat, mass=mass, com=com, cable_mass=weight, ea=ea,
                  f_min=fmin_c, f_max=fmax, name=f"{robot.get('name') or path.stem} (WireX)", home=home)


def load(path):
    """Load a CASPR model or a WireX file (dispatch on the name; see the module docstring)."""
    p = Path(path)
    n = p.name.lower()
    if p.is_dir() or n.endswith("_cables.xml") or n.endswith("_bodies.xml"):
        return load_caspr(p)
    if n.endswith(".wcrfx"):
        return load_wirex(p)
    raise RobotFileError(f"{p}: unsupported robot file type {p.suffix!r}", path=str(p), key=None,
                         expected=".toml, CASPR *_cables.xml/*_bodies.xml (or their folder), or WireX .wcrfx")
