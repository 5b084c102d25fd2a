"""Example robots shipped with parakin: the built-in presets and real robot files from
CASPR (BSD-3-Clause) and WireX (MIT), unchanged, with their licences, in
``parakin/data/`` (see ``parakin/data/README.md``).

``pk.examples()`` lists them by name with a one-line description read from the file;
``pk.load_robot("caspr:IPAnema_2")`` / ``pk.load_robot("wirex:CoGiRo")`` loads one.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from ._xml import parse_xml

#: Folder of the bundled robot files.
DATA = Path(__file__).resolve().parents[1] / "data"

_PRESETS = {
    "fast-2001": "FAST feed cabin of Su et al. 2001: 6 sagging cables from towers of radius 250 m, cabin 20 t",
    "h4-chapter": "H4 Schoenflies robot of the InTech chapter (h = d = 6, Qz = 42; the chapter's millimetres)",
}


def _caspr_names():
    return sorted(p.name for p in (DATA / "caspr").iterdir() if p.is_dir() and any(p.glob("*_cables.xml")))


def _wirex_names():
    return sorted(p.stem for p in (DATA / "wirex").glob("*.wcrfx"))


def example_path(name: str) -> Path:
    """The bundled file (WireX) or folder (CASPR) of ``"caspr:NAME"`` / ``"wirex:NAME"``;
    ``KeyError`` listing the examples for anything else."""
    src, _, stem = name.partition(":")
    if src == "caspr" and stem in _caspr_names():
        return DATA / "caspr" / stem
    if src == "wirex" and stem in _wirex_names():
        return DATA / "wirex" / f"{stem}.wcrfx"
    raise KeyError(f"unknown example robot {name!r}; examples: {', '.join(examples())}")


def _describe_caspr(stem: str) -> str:
    folder = DATA / "caspr" / stem
    cables = parse_xml(next(folder.glob("*_cables.xml")))
    sets = cables.findall("cable_set")
    want = cables.get("default_cable_set")
    cset = next((s for s in sets if s.get("id") == want), sets[0] if sets else None)
    m = 0 if cset is None else sum(1 for c in cset if c.tag.startswith("cable_"))
    return f"CASPR model {stem}: {m} cables, ideal (massless, inextensible)"


def _describe_wirex(stem: str) -> str:
    root = parse_xml(DATA / "wirex" / f"{stem}.wcrfx")
    robot = root.find("robot")
    name = (robot.get("name") or "").strip() if robot is not None else ""
    m = len(robot.find("geometry").findall("chain")) if robot is not None and robot.find("geometry") is not None else 0
    pl = robot.find("platform") if robot is not None else None
    mass = pl.get("mass") if pl is not None else None
    what = f"WireX file {stem}.wcrfx" + (f" ('{name}')" if name and name != stem else "")
    tail = f"{m} cables" + (f", platform {float(mass):g} kg" if mass else "")
    if m < 6:
        tail += " (planar: parakin loads spatial robots with at least 6 cables)"
    return f"{what}: {tail}"


@lru_cache(maxsize=1)
def _table() -> tuple:
    rows = list(_PRESETS.items())
    rows += [(f"caspr:{s}", _describe_caspr(s)) for s in _caspr_names()]
    rows += [(f"wirex:{s}", _describe_wirex(s)) for s in _wirex_names()]
    return tuple(rows)


def examples() -> dict:
    """Name → one-line description of every robot parakin ships (presets, CASPR models,
    WireX files); each name works with :func:`parakin.load_robot`."""
    return dict(_table())


__all__ = ["examples", "example_path", "DATA"]
