"""Reference data: CSV files with ``#`` comment lines (their sources) and a header row, and the
published value an overtopping section names beside its measurement (its model,
:class:`OvertoppingReference`, is part of the experiment: ``sphframe.experiment.reference``)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from sphframe.experiment.reference import OvertoppingReference, without_references  # noqa: F401  (re-exported)

#: the project's reference data (each file names its source in its header lines)
DATA = Path(__file__).resolve().parents[2] / "validation" / "data"


def reference_data(name: str | Path) -> dict:
    """A reference CSV as a dict of columns: a path, or the name of a file in ``validation/data``."""
    path = Path(name)
    if not path.is_file():
        path = DATA / name
    if not path.is_file():
        raise FileNotFoundError(f"reference data {str(name)!r} not found (a path, or a file of {DATA})")
    lines = [l for l in path.read_text().splitlines() if l.strip() and not l.startswith("#")]
    head = [h.strip() for h in lines[0].split(",")]
    rows = np.array([[float(v) for v in l.split(",")] for l in lines[1:]])
    return {h: rows[:, k] for k, h in enumerate(head)}
