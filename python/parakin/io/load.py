"""``pk.load_robot``: a robot from a preset name or a file.

* a preset name: ``"fast-2001"`` or ``"h4-chapter"``;
* a parakin TOML robot file (``*.toml``, written by ``robot.to_toml(path)``);
* a CASPR model: ``NAME_cables.xml`` + ``NAME_bodies.xml`` (either file, or their folder);
* a WireX ``.wcrfx`` file;
* a bundled example: ``"caspr:NAME"`` or ``"wirex:NAME"`` (:func:`parakin.examples` lists them).

Malformed or incomplete files raise :class:`parakin.errors.RobotFileError` naming the file,
the key and what was expected.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..cable.model import CableRobot
from ..errors import InputError, ModelError, RobotFileError
from ..h4.model import H4
from ._read import as_path
from .caspr import read_caspr
from .examples import example_path, examples
from .toml import read_toml
from .wirex import read_wirex

PRESETS = ("fast-2001", "h4-chapter")


def preset(name: str):
    """A built-in robot by name (``fast-2001`` | ``h4-chapter``); an unknown name raises
    ``KeyError``, a name that is not a string :class:`~parakin.errors.InputError`."""
    if not isinstance(name, str):
        raise InputError(f"a preset name is a string ({', '.join(PRESETS)}), got {type(name).__name__}", name="name")
    key = name.lower().replace("_", "-")
    if key in ("fast-2001", "fast2001", "fast"):
        return CableRobot.fast_2001()
    if key in ("h4-chapter", "h4chapter", "h4"):
        return H4.chapter_example()
    raise KeyError(f"unknown preset {name!r}; presets: {', '.join(PRESETS)}")


def _build(cls, path, kwargs, expected):
    """Construct ``cls(**kwargs)``, turning a :class:`ModelError` into a
    :class:`RobotFileError` that names the file."""
    try:
        return cls(**kwargs)
    except ModelError as exc:
        key = getattr(exc, "field", None)
        raise RobotFileError(f"{path}: invalid robot: {exc}", path=str(path), key=key, expected=expected,
                             field=key) from None


def load_toml(path):
    """Load a parakin TOML robot file."""
    path = Path(path)
    kind, args = read_toml(path)
    cls = CableRobot if kind == "cable" else H4
    return _build(cls, path, args, f"a valid {kind} robot")


def load_caspr(path):
    """Load a CASPR model (either file of the pair, or its folder) as a :class:`CableRobot`
    (see :mod:`parakin.io.caspr`)."""
    cpath, args = read_caspr(path)
    return _build(CableRobot, cpath, args, "a valid cable robot (m >= 6 cables)")


def load_wirex(path):
    """Load a WireX ``.wcrfx`` file as a :class:`CableRobot` (see :mod:`parakin.io.wirex`)."""
    path, args = read_wirex(path)
    return _build(CableRobot, path, args, "a valid cable robot (m >= 6 cables)")


def load_robot(path):
    """Load a robot from a preset name, a bundled example (``"caspr:IPAnema_2"``,
    ``"wirex:CoGiRo"``; see :func:`parakin.examples`) or a file (see the module docstring)."""
    if isinstance(path, str) and not os.path.exists(path):
        try:
            return preset(path)
        except KeyError:
            pass
        if path.startswith(("caspr:", "wirex:")):
            try:
                return load_robot(example_path(path))
            except KeyError as exc:
                raise FileNotFoundError(exc.args[0]) from None
    p = as_path(path)
    try:
        exists = p.exists()
    except OSError as exc:  # e.g. a name longer than the file system allows
        raise RobotFileError(f"{str(path)[:200]!r}: cannot access ({exc.strerror})", path=str(path), key=None,
                             expected="an existing robot file or a preset name") from None
    if not exists:
        raise FileNotFoundError(f"no robot file, preset or example named {str(path)!r} (presets and examples: "
                                f"{', '.join(examples())})")
    n = p.name.lower()
    if p.suffix.lower() == ".toml":
        return load_toml(p)
    if p.is_dir() or n.endswith("_cables.xml") or n.endswith("_bodies.xml"):
        return load_caspr(p)
    if n.endswith(".wcrfx"):
        return load_wirex(p)
    raise RobotFileError(f"{p}: unsupported robot file type {p.suffix!r}", path=str(p), key=None,
                         expected=".toml, CASPR *_cables.xml/*_bodies.xml (or their folder), or WireX .wcrfx")


__all__ = ["examples", "load_robot", "load_toml", "load_caspr", "load_wirex", "preset", "PRESETS"]
