"""Hardened XML reading for robot files (CASPR, WireX).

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

from ..errors import RobotFileError
from ._read import MAX_BYTES, read_bytes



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
    data = read_bytes(path, "robot file (XML)")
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
    except (LookupError, ValueError, RecursionError) as exc:  # unknown encoding, bad bytes, absurd nesting
        raise RobotFileError(f"{path}: unreadable XML ({type(exc).__name__}: {exc})", path=str(path), key=None,
                             expected="well-formed UTF-8 or Latin-1 XML") from None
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


__all__ = ["parse_xml", "MAX_BYTES"]
