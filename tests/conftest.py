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


def load_csv(name):
    """Reference CSV from validation/data (the same reader the study and validation scripts use)."""
    from sphframe.studies.study import reference_data

    return reference_data(name)


@pytest.fixture(scope="session")
def registry():
    from sphframe.registry import get_registry

    return get_registry()
