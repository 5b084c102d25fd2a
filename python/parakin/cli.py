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


def _robot(name):
    from .io import load_robot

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
    poses = [np.array([float(x) for x in chunk.replace(",", " ").split()]) for chunk in text.split(";") if chunk.strip()]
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


def cmd_analyze(args):
    from .report import analyze

    r = _robot(args.robot)
    t0 = time.perf_counter()
    path = analyze(r, args.out, progress=not args.no_progress, quick=args.quick)
    print(f"wrote {path} and {path.with_suffix('.html')} in {time.perf_counter() - t0:.1f} s")
    return 0


def cmd_reproduce(args):
    from .report import reproduce

    t0 = time.perf_counter()
    path = reproduce(args.out, progress=not args.no_progress)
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
    from .errors import ParakinError

    try:
        return args.fn(args)
    except (ParakinError, FileNotFoundError, KeyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
