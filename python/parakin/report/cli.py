"""The ``parakin`` command line.

    parakin info ROBOT
    parakin ik ROBOT POSE...           (pose values, or several poses separated by ';')
    parakin analyze ROBOT --out DIR    (design report: Markdown + self-contained HTML)
    parakin reproduce --out DIR        (every checked number of both seed papers)

ROBOT is a preset name (fast-2001 | h4-chapter) or a robot file (parakin TOML, ...).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from ..errors import ParakinError
from ..io.load import load_robot
from .analyze import analyze, reproduce


def _robot(name):
    return load_robot(name)


def cmd_info(args):
    r = _robot(args.robot)
    print(repr(r))
    for k, v in r.to_dict().items():
        print(f"  {k}: {v}")
    return 0


def cmd_ik(args):
    r = _robot(args.robot)
    text = " ".join(args.pose)
    poses = []
    for chunk in text.split(";"):
        vals = []
        for tok in chunk.replace(",", " ").split():
            try:
                v = float(tok)
            except ValueError:
                print(f"error: not a number: {tok!r} (pose values are decimal numbers)", file=sys.stderr)
                return 2
            if not np.isfinite(v):
                print(f"error: not a finite number: {tok!r}", file=sys.stderr)
                return 2
            vals.append(v)
        if vals:
            poses.append(np.array(vals))
    if not poses:
        print("error: no pose given (pose values, several poses separated by ';')", file=sys.stderr)
        return 2
    k = 6 if r.kind == "cable" else 4
    for p in poses:
        if p.size != k:
            print(f"error: a {r.kind} pose has {k} values, got {p.size}: {p.tolist()}", file=sys.stderr)
            return 2
        try:
            print(np.array2string(r.ik(p), precision=6, max_line_width=200))
        except Exception as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
    return 0


def _out_dir(out):
    if not str(out).strip():
        raise ValueError("--out needs a folder name")
    return out


def cmd_analyze(args):
    out = _out_dir(args.out)
    r = _robot(args.robot)
    t0 = time.perf_counter()
    path = analyze(r, out, progress=not args.no_progress, quick=args.quick)
    print(f"wrote {path} and {path.with_suffix('.html')} in {time.perf_counter() - t0:.1f} s")
    return 0


def cmd_reproduce(args):
    out = _out_dir(args.out)
    t0 = time.perf_counter()
    path = reproduce(out, progress=not args.no_progress)
    print(f"wrote {path} and {path.with_suffix('.html')} in {time.perf_counter() - t0:.1f} s")
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="parakin", description="Analysis of parallel manipulators (cable robots, H4).")
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("info", help="print a robot's parameters")
    s.add_argument("robot")
    s.set_defaults(fn=cmd_info)
    s = sub.add_parser("ik", help="inverse kinematics of one or more poses")
    s.add_argument("robot")
    s.add_argument("pose", nargs="+", help="pose values; separate poses with ';'")
    s.set_defaults(fn=cmd_ik)
    s = sub.add_parser("analyze", help="write a design report")
    s.add_argument("robot")
    s.add_argument("--out", required=True)
    s.add_argument("--quick", action="store_true", help="coarser grids")
    s.add_argument("--no-progress", action="store_true")
    s.set_defaults(fn=cmd_analyze)
    s = sub.add_parser("reproduce", help="reproduce every checked number of the seed papers")
    s.add_argument("--out", required=True)
    s.add_argument("--no-progress", action="store_true")
    s.set_defaults(fn=cmd_reproduce)
    args = p.parse_args(argv)
    try:
        return args.fn(args)
    except (ParakinError, OSError, KeyError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
