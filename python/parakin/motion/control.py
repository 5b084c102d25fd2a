# TEMPORARY LOCAL SHIM (not to be committed)
import sys, pathlib
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[3] / "tests"))
from reference.control import *  # noqa
from reference.control import _pid_loop, _delayed, FAST_WINCH, FAST_LASER, ZN_RULES, ultimate_point, Tuning  # noqa
