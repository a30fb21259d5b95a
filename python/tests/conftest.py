"""Shared fixtures: the CLI binary (PLUMB_CLI, set by CTest), the bundled example, and
helpers comparing nested calibration dictionaries number by number."""

import math
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("PLUMB_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))
EXAMPLE = str(SOURCE_DIR / "examples" / "mems_protocol.csv")


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("PLUMB_CLI")
    if not path or not os.path.exists(path):
        pytest.fail("PLUMB_CLI must name the plumb binary (CTest sets it)")

    def run(*args, check=True):
        r = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"plumb {' '.join(map(str, args))}: exit {r.returncode}: {r.stderr}")
        return r

    return run


def assert_close(a, b, rel, where="", atol=0.0):
    """Every number of `a` within `rel` (relative) of `b`, every other leaf equal."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), f"{where}: keys {a.keys()} != {b.keys()}"
        for k in a:
            assert_close(a[k], b[k], rel, f"{where}.{k}", atol)
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{where}: lengths differ"
        for i, (x, y) in enumerate(zip(a, b)):
            assert_close(x, y, rel, f"{where}[{i}]", atol)
    elif isinstance(a, float) or isinstance(b, float):
        assert math.isclose(a, b, rel_tol=rel, abs_tol=atol), f"{where}: {a!r} != {b!r}"
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"
