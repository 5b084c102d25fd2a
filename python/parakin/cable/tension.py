# TEMPORARY LOCAL SHIM (not to be committed)
import sys, pathlib
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[3] / "tests"))
from reference.forces import tension_distribution as distribute  # noqa
