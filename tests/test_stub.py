"""``parakin/_core.pyi`` against the extension's real signatures (``mypy.stubtest``, as
pydantic-core does): every function and class of ``parakin._core`` is in the stub with the
same parameter names, kinds and defaults, and the stub names nothing the extension lacks."""

import os
import subprocess
import sys

import pytest

pytest.importorskip("mypy")


def test_core_stub_matches_the_extension():
    cmd = [sys.executable, "-m", "mypy.stubtest", "parakin._core", "--concise", "--ignore-disjoint-bases"]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-6000:] + out.stderr[-2000:]


def test_the_stub_check_can_fail(tmp_path):
    """stubtest really compares signatures: a stub with a wrong parameter name fails."""
    import parakin

    pkg = tmp_path / "parakin"
    pkg.mkdir()
    stub = (parakin.__path__[0] + "/_core.pyi")
    text = open(stub).read().replace("def status_codes() ->", "def status_codes(wrong: int) ->", 1)
    (pkg / "__init__.pyi").write_text("")
    (pkg / "_core.pyi").write_text(text)
    cmd = [sys.executable, "-m", "mypy.stubtest", "parakin._core", "--concise", "--ignore-disjoint-bases"]
    env = dict(os.environ, MYPYPATH=str(tmp_path))  # the broken stub shadows the package's
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    assert out.returncode != 0 and "status_codes" in out.stdout, out.stdout[-2000:]
