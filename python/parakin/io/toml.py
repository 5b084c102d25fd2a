"""parakin TOML robot files: reading into constructor arguments and writing a robot.

Written by ``robot.to_toml(path)``, read by :func:`parakin.load_robot`. Format (version 1)::

    format = "parakin-robot"
    version = 1
    kind = "cable"            # or "h4"
    name = "my robot"
    # cable: base (m×3), platform (m×3), mass, com, cable_mass, f_min, f_max, g,
    #        optional ea, home (6)
    # h4:    rail_origins (4×3), rail_dirs (4×3), rod_lengths (4), h, d, e1, e2, axis,
    #        home (4), optional u (4×3) and limits (an inline table of H4Limits fields)

Lengths in metres (kinematics alone is unit-consistent), masses in kg, forces in N;
scalars are accepted where one value per cable is expected. Malformed or incomplete files
raise :class:`parakin.errors.RobotFileError` naming the file, the key and what was
expected.
"""

from __future__ import annotations

import math
from pathlib import Path

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover
    import tomli as tomllib

from ..errors import RobotFileError
from ._read import as_path, read_bytes

_CABLE_REQUIRED = {"base": "an (m, 3) array of numbers", "platform": "an (m, 3) array of numbers",
                   "mass": "a number (kg)"}
_CABLE_OPTIONAL = {"com": "3 numbers", "cable_mass": "a number or m numbers (kg/m)",
                   "ea": "a number or m numbers (N)", "f_min": "a number or m numbers (N)",
                   "f_max": "a number or m numbers (N)", "g": "a number (m/s^2)", "home": "6 numbers"}
_H4_REQUIRED = {"rail_origins": "a (4, 3) array of numbers", "rod_lengths": "4 numbers",
                "h": "a number", "d": "a number"}
_H4_OPTIONAL = {"rail_dirs": "a (4, 3) array of numbers", "e1": "4 signs (+1/-1)", "e2": "4 signs (+1/-1)",
                "axis": "3 numbers", "home": "4 numbers",
                "u": "a (4, 3) array of numbers", "limits": "a table of H4Limits fields"}


def _err(path, key, expected, got=None):
    msg = f"{path}: key {key!r}: expected {expected}"
    if got is not None:
        msg += f", got {got!r}"
    return RobotFileError(msg, path=str(path), key=key, expected=expected, field=key)


def _number_tree(path, key, value, expected):
    """``value`` if it is a number or a (nested, at most 2-deep) list of numbers of a size a
    double can hold; else :class:`RobotFileError` naming the key."""
    def check(v, depth):
        if isinstance(v, bool) or not isinstance(v, (int, float, list)) or depth > 2:
            raise _err(path, key, expected, v if depth <= 2 else "an array nested deeper than 2")
        if isinstance(v, int) and abs(v) > 2**1023:
            raise _err(path, key, expected, f"an integer of {len(str(abs(v)))} digits")
        if isinstance(v, list):
            for x in v:
                check(x, depth + 1)
    check(value, 0)
    return value


def read_toml(path: Path) -> tuple[str, dict]:
    """Read a parakin TOML robot file: ``(kind, constructor keyword arguments)``."""
    data = read_bytes(path, "robot file (TOML)")
    try:
        doc = tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise RobotFileError(f"{path}: not UTF-8 text ({exc})", path=str(path), key=None,
                             expected="a UTF-8 TOML file") from None
    except (tomllib.TOMLDecodeError, RecursionError, OverflowError, ValueError) as exc:
        raise RobotFileError(f"{path}: not valid TOML: {type(exc).__name__}: {exc}", path=str(path), key=None,
                             expected="TOML") from None
    fmt = doc.get("format", "parakin-robot")
    if fmt != "parakin-robot":
        raise _err(path, "format", '"parakin-robot"', fmt)
    version = doc.get("version", 1)
    if version != 1:
        raise _err(path, "version", "1", version)
    kind = doc.get("kind")
    if kind not in ("cable", "h4"):
        raise _err(path, "kind", '"cable" or "h4"', kind)
    required, optional = (_CABLE_REQUIRED, _CABLE_OPTIONAL) if kind == "cable" else (_H4_REQUIRED, _H4_OPTIONAL)
    known = set(required) | set(optional) | {"format", "version", "kind", "name"}
    unknown = sorted(set(doc) - known)
    if unknown:
        raise _err(path, unknown[0], f"one of {sorted(known)}", doc[unknown[0]])
    args = {}
    for key, expected in required.items():
        if key not in doc:
            raise RobotFileError(f"{path}: missing key {key!r} (expected {expected})", path=str(path), key=key,
                                 expected=expected, field=key)
        args[key] = _number_tree(path, key, doc[key], expected)
    for key, expected in optional.items():
        if key in doc:
            # tables (H4 limits) are passed through; the model validates them
            if isinstance(doc[key], dict) and key == "limits":
                args[key] = doc[key]
                continue
            args[key] = _number_tree(path, key, doc[key], expected)
    name = doc.get("name", path.stem)
    if not isinstance(name, str):
        raise _err(path, "name", "a string", name)
    args["name"] = name
    return kind, args


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int,)) and not isinstance(v, bool):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            raise ValueError("NaN cannot be written to a robot file")
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):  # inline table, e.g. H4 limits
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def save_toml(robot, path) -> None:
    """Write ``robot`` as a parakin TOML file (floats written with full precision). A path
    that is not a str/os.PathLike raises :class:`~parakin.errors.InputError`; a file that
    cannot be written raises the ``OSError`` of the operating system."""
    path = as_path(path)
    d = robot.to_dict()
    lines = ["# parakin robot file", 'format = "parakin-robot"', "version = 1"]
    for key in ("kind", "name"):
        lines.append(f"{key} = {_toml_value(d.pop(key))}")
    for key, value in d.items():
        if isinstance(value, list) and value and isinstance(value[0], list):
            inner = ",\n  ".join(_toml_value(row) for row in value)
            lines.append(f"{key} = [\n  {inner},\n]")
        else:
            lines.append(f"{key} = {_toml_value(value)}")
    path.write_text("\n".join(lines) + "\n")


__all__ = ["read_toml", "save_toml"]
