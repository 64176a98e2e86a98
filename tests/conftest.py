"""Shared fixtures.  Compiled loops are built once per plugin combination and scene constants, so
tests reuse a few session-scoped simulations instead of building new ones."""
from __future__ import annotations

from pathlib import Path

import numba
import numpy as np
import pytest

# Test scenes are small (< 5k particles): one thread is faster than two there, and far faster when
# the machine is shared (OpenMP barriers wait for a descheduled thread).  test_threads.py checks
# that two threads give the same numbers.
numba.set_num_threads(1)

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "validation" / "data"


def load_csv(name):
    """Reference CSV (comment lines start with #, first non-comment line is the header)."""
    lines = [l for l in (DATA / name).read_text().splitlines() if l and not l.startswith("#")]
    header = lines[0].split(",")
    rows = np.array([[float(v) for v in l.split(",")] for l in lines[1:]])
    return {h: rows[:, k] for k, h in enumerate(header)}


@pytest.fixture(scope="session")
def registry():
    from sphframe.registry import get_registry

    return get_registry()
