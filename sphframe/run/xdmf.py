"""The ParaView view of a run: an XDMF 3 file beside its HDF5 file that points into its snapshots.

``<stem>.xdmf`` holds no data: a temporal collection with one grid per snapshot (Polyvertex
topology, one vertex per particle), whose items are HDF references such as
``run.h5:/snapshots/000000/pos``.  Positions and velocities are stored as (dim, N) arrays; each row
is cut out with a HyperSlab and the rows are joined into the N x 3 points (and vectors) VTK wants,
z = 0 in 2D (``JOIN($0, $1, 0 * $0)``), so nothing is copied.  Point data: velocity (m/s), density
(kg/m^3), pressure (Pa) and kind (0 fluid, 1 wall, 2 paddle).  Checked with VTK's
``vtkXdmfReader`` (ParaView's "XDMF Reader"): every snapshot is a time step, every particle a point.
"""
from __future__ import annotations

import os
from pathlib import Path
from xml.sax.saxutils import quoteattr


def xdmf_path(h5_path) -> Path:
    return Path(h5_path).with_suffix(".xdmf")


def _item(ref: str, dims: str, number: str = "Float", precision: int = 8) -> str:
    return (f'<DataItem Dimensions="{dims}" NumberType="{number}" Precision="{precision}" '
            f'Format="HDF">{ref}</DataItem>')


def _row(ref: str, row: int, dim: int, n: int) -> str:
    """Row ``row`` of a (dim, n) dataset as an n-vector."""
    return (f'<DataItem ItemType="HyperSlab" Dimensions="{n}">'
            f'<DataItem Dimensions="3 2" Format="XML">{row} 0 1 1 1 {n}</DataItem>'
            f'{_item(ref, f"{dim} {n}")}</DataItem>')


def _vectors(ref: str, dim: int, n: int) -> str:
    """A (dim, n) dataset as n x 3 vectors (z = 0 in 2D)."""
    rows = "".join(_row(ref, d, dim, n) for d in range(dim))
    third = "$2" if dim == 3 else "0 * $0"
    return f'<DataItem ItemType="Function" Function="JOIN($0, $1, {third})" Dimensions="{n} 3">{rows}</DataItem>'


def xdmf_text(h5_name: str, dim: int, n: int, snapshots) -> str:
    """The XDMF document for ``snapshots``, a sequence of (group name, time s); ``h5_name`` is the
    run file's name as seen from the XDMF file (same folder)."""
    grids = []
    for key, t in snapshots:
        base = f"{h5_name}:/snapshots/{key}"
        grids.append(
            f'  <Grid Name="snapshot_{key}" GridType="Uniform">\n'
            f'   <Time Value="{float(t)!r}"/>\n'
            f'   <Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>\n'
            f'   <Geometry GeometryType="XYZ">{_vectors(base + "/pos", dim, n)}</Geometry>\n'
            f'   <Attribute Name="velocity" AttributeType="Vector" Center="Node">'
            f'{_vectors(base + "/vel", dim, n)}</Attribute>\n'
            f'   <Attribute Name="density" AttributeType="Scalar" Center="Node">{_item(base + "/rho", str(n))}</Attribute>\n'
            f'   <Attribute Name="pressure" AttributeType="Scalar" Center="Node">{_item(base + "/pressure", str(n))}</Attribute>\n'
            f'   <Attribute Name="kind" AttributeType="Scalar" Center="Node">'
            f'{_item(h5_name + ":/particles/kind", str(n), "Char", 1)}</Attribute>\n'
            f'  </Grid>\n')
    return ('<?xml version="1.0" ?>\n<Xdmf Version="3.0">\n <Domain>\n'
            f'  <Grid Name={quoteattr(Path(h5_name).stem)} GridType="Collection" CollectionType="Temporal">\n'
            + "".join(grids) + "  </Grid>\n </Domain>\n</Xdmf>\n")


def write_xdmf_file(path, text: str) -> None:
    """Write ``text`` aside and rename it over ``path`` (a reader never sees half a file)."""
    path = Path(path)
    tmp = path.with_name(f"{path.name}.tmp-{os.getpid()}")
    try:
        tmp.write_text(text)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
