"""Paths for the suite: GRANSEG_CLI (the granseg tool; default ../../build/
granseg) and the library (GRANSEG_LIB, see granseg._lib).  ctest sets both."""
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))  # the package of this tree


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("GRANSEG_CLI", os.path.join(HERE, "..", "..", "build", "granseg"))
    if not os.path.exists(path):
        pytest.fail("the granseg tool is not at %s (set GRANSEG_CLI)" % path)

    def run(*args):
        r = subprocess.run([path] + [str(a) for a in args], capture_output=True, text=True,
                           env=dict(os.environ, OMP_NUM_THREADS="1"))
        assert r.returncode == 0, "granseg %s: exit %d\n%s" % (" ".join(map(str, args)),
                                                              r.returncode, r.stderr)
        return r
    return run


@pytest.fixture(scope="session")
def default_run(cli, tmp_path_factory):
    """`granseg run` of the default case (8 rotations), once for the session."""
    d = tmp_path_factory.mktemp("default")
    cli("run", "--out", d, "--no-figures", "--quiet")
    return str(d)
