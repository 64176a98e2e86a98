"""The scene's geometry as a probe's placement check sees it, from the experiment alone (no particle
is built): the wall polylines (walls, tanks, flumes' bed and end walls), the paddles' rest positions,
the water at rest, the still-water level and the flumes' labelled segments.

A probe config with a ``check_placement(scene)`` method (:class:`sphframe.interfaces.ProbeConfig`)
receives a :class:`SceneGeometry` when the experiment is validated (``sphframe validate``, the start
of ``sphframe run``); it raises ``ValueError`` with one line saying what is misplaced and the fix.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sphframe.experiment.primitives import expand_scene
from sphframe.experiment.scene import points_in_polygon, wall_polylines


@dataclass(frozen=True)
class WallLine:
    """One wall polyline of the scene, walked with the water on its left."""

    label: str  # e.g. "scene.0 (flume)"
    points: np.ndarray  # (n, 2) vertices (m)
    closed: bool

    def segments(self):
        pts = self.points
        pairs = list(zip(pts[:-1], pts[1:]))
        return pairs + ([(pts[-1], pts[0])] if self.closed else [])


@dataclass(frozen=True)
class Nearest:
    """The wall segment nearest a point: its distance (m), the side the point is on (> 0 the wet
    side, < 0 inside the solid), the wall, the foot of the perpendicular and the unit tangent."""

    distance: float
    side: float
    wall: WallLine
    foot: np.ndarray
    tangent: np.ndarray


@dataclass(frozen=True)
class SegmentSpan:
    """A flume segment by its label: the flume's scene index, the segment's index and its extent."""

    label: str
    scene: int
    index: int
    x_from: float
    x_to: float
    y_low: float
    y_high: float


def scene_levels(exp) -> tuple[float, float]:
    """(still-water level, deepest water depth) in m: ``still_water_level`` and ``depth`` where the
    experiment gives them, else from the fluid primitives (the highest surface, the deepest column)."""
    tops, bottoms = [], []
    for _, item in expand_scene(exp.scene):
        if item.type == "fluid_block":
            tops.append(item.surface if item.surface is not None else item.upper[-1])
            bottoms.append(item.lower[-1])
        elif item.type == "fluid_polygon":
            ys = [p[-1] for p in item.points]
            tops.append(item.surface if item.surface is not None else max(ys))
            bottoms.append(min(ys))
    swl = exp.still_water_level if exp.still_water_level is not None else max(tops)
    depth = exp.depth if exp.depth is not None else max(t - b for t, b in zip(tops, bottoms))
    return float(swl), float(depth)


def still_water_level(exp) -> float:
    """The experiment's still-water level (m): ``still_water_level``, or the highest fluid surface."""
    return scene_levels(exp)[0]


def _vertical_crossings(points: np.ndarray, closed: bool, x: float) -> list[float]:
    """The heights y where the polyline crosses the vertical line through x (vertical parts at x
    give both their ends)."""
    pts = np.vstack([points, points[:1]]) if closed else np.asarray(points, float)
    (xa, ya), (xb, yb) = pts[:-1].T, pts[1:].T
    vertical = xa == xb
    at = vertical & (xa == x)
    span = ~vertical & (np.minimum(xa, xb) <= x) & (x <= np.maximum(xa, xb))
    with np.errstate(divide="ignore", invalid="ignore"):
        y = ya[span] + (yb[span] - ya[span]) * (x - xa[span]) / (xb[span] - xa[span])
    return [float(v) for v in np.concatenate([ya[at], yb[at], y])]


def _to_segments(px, py, a, b):
    """Distances (n, m) of points (n,) to segments a-b (m, 2) and the side of each (> 0: left)."""
    t = b - a
    L2 = np.maximum(np.sum(t * t, axis=1), 1e-300)
    rx, ry = px[:, None] - a[:, 0], py[:, None] - a[:, 1]
    s = np.clip((rx * t[:, 0] + ry * t[:, 1]) / L2, 0.0, 1.0)
    dist = np.hypot(rx - s * t[:, 0], ry - s * t[:, 1])
    side = t[:, 0] * ry - t[:, 1] * rx
    return dist, side, s


class SceneGeometry:
    """The geometry of an experiment's scene in 2D (see the module docstring)."""

    def __init__(self, exp):
        self.dx = float(exp.dx)
        self.still_water_level = still_water_level(exp)
        self.walls = [WallLine(f"scene.{k} ({exp.scene[k].type})", pts, bool(closed))
                      for k, pts, closed in wall_polylines(exp)]
        #: (label, x) of every wavemaker with a rest position ``x``: the paddle faces (m)
        self.paddles = [(f"wavemakers.{k} ({wm.type})", float(wm.x)) for k, wm in enumerate(exp.wavemakers)
                        if isinstance(getattr(wm, "x", None), (int, float))]
        self.water = []  # outlines (n, 2) of the water at rest
        for _, item in expand_scene(exp.scene):
            if item.type == "fluid_block":
                (x0, y0), (x1, y1) = item.lower[:2], item.upper[:2]
                self.water.append(np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float))
            elif item.type == "fluid_polygon":
                self.water.append(np.asarray(item.points, float)[:, :2])
        self.flumes = [(k, item) for k, item in enumerate(exp.scene) if item.type == "flume"]
        segs = [(a, b, w) for w, wall in enumerate(self.walls) for a, b in wall.segments()]
        self._a = np.array([a for a, _, _ in segs], float).reshape(-1, 2)
        self._b = np.array([b for _, b, _ in segs], float).reshape(-1, 2)
        self._owner = np.array([w for _, _, w in segs], int)

    # ---- walls ---------------------------------------------------------------------------------
    def _nearest(self, px, py):
        """Per point: (distance, side, index of the nearest wall segment, position along it 0..1);
        at a shared vertex the segment the point is in front of wins."""
        dist, side, s = _to_segments(px, py, self._a, self._b)
        best = dist.min(axis=1)
        j = np.argmax(np.where(dist <= best[:, None] + 1e-12, side, -np.inf), axis=1)
        rows = np.arange(px.size)
        return best, side[rows, j], j, s[rows, j]

    def nearest_wall(self, point) -> Nearest | None:
        """The wall segment nearest ``point`` [x, y] (m); None in a scene without walls."""
        if not len(self._a):
            return None
        d, side, j, s = (v[0] for v in self._nearest(np.array([float(point[0])]), np.array([float(point[1])])))
        a, b = self._a[j], self._b[j]
        t = b - a
        return Nearest(float(d), float(side), self.walls[self._owner[j]], a + float(s) * t, t / np.hypot(*t))

    def wall_distance(self, points) -> np.ndarray:
        """Distance (m) of each of ``points`` (n, 2) to the nearest wall (inf without walls)."""
        pts = np.asarray(points, float).reshape(-1, 2)
        if not len(self._a):
            return np.full(len(pts), np.inf)
        chunk = max(1, 2_000_000 // len(self._a))
        return np.concatenate([self._nearest(pts[i:i + chunk, 0], pts[i:i + chunk, 1])[0]
                               for i in range(0, len(pts), chunk)]) if len(pts) else np.zeros(0)

    def solid_top(self, x: float) -> float | None:
        """The highest level at which a wall crosses the vertical line through x (m), e.g. the
        bed or the crest under x; None where no wall passes under or over x."""
        ys = [y for wall in self.walls for y in _vertical_crossings(wall.points, wall.closed, x)]
        return max(ys) if ys else None

    def below_bed(self, point) -> bool:
        """Whether ``point`` lies below every wall that crosses the vertical line through it: under
        the bed."""
        ys = [y for wall in self.walls for y in _vertical_crossings(wall.points, wall.closed, float(point[0]))]
        return bool(ys) and float(point[1]) < min(ys)

    # ---- water at rest -------------------------------------------------------------------------
    def depth_at(self, x: float) -> float:
        """Thickness of the water at rest over x (m): the vertical extent of the fluid primitives."""
        total = 0.0
        for poly in self.water:
            ys = sorted(_vertical_crossings(poly, True, x))
            lo, hi = float(poly[:, 0].min()), float(poly[:, 0].max())
            if not lo < x < hi or len(ys) < 2:
                continue
            # even-odd: the inside stretches of the vertical line
            ys = np.unique(np.round(ys, 12))
            mids = 0.5 * (ys[:-1] + ys[1:])
            inside = points_in_polygon(np.full(mids.shape, x), mids, poly)
            total += float(np.sum(np.diff(ys)[inside]))
        return total

    def water_spans(self) -> list[tuple[float, float]]:
        """The x ranges (m) the water at rest covers, overlapping ones merged, seaward first."""
        spans = sorted((float(p[:, 0].min()), float(p[:, 0].max())) for p in self.water)
        out: list[list[float]] = []
        for a, b in spans:
            if out and a <= out[-1][1]:
                out[-1][1] = max(out[-1][1], b)
            else:
                out.append([a, b])
        return [(a, b) for a, b in out]

    def span_end(self, x_end: float, inward: float) -> tuple[str, str] | None:
        """What bounds the water at rest at x_end (``inward``: +1 the water lies at larger x, -1 at
        smaller): ("paddle", label) where a paddle stands, ("wall", label) where a wall stands in
        the water, None at a shoreline or a free face."""
        for label, xp in self.paddles:
            if abs(xp - x_end) <= 0.5 * self.dx:
                return "paddle", label
        probe = x_end + inward * 0.25 * self.dx
        depth = self.depth_at(probe)
        if depth < self.dx:  # the water thins out: a shoreline
            return None
        top = self.still_water_level
        near = self.nearest_wall([x_end, top - 0.5 * depth])
        if near is not None and near.distance <= 0.5 * self.dx:
            return "wall", near.wall.label
        return None

    # ---- flumes --------------------------------------------------------------------------------
    def segment(self, label: str) -> SegmentSpan | None:
        """The flume segment labelled ``label`` (the first, in scene order); None if none is."""
        for k, flume in self.flumes:
            for i, seg in enumerate(flume.segments or []):
                if seg.label == label:
                    return SegmentSpan(label, k, i, *flume.segment_span(i))
        return None

    def segment_labels(self) -> list[str]:
        return [seg.label for _, flume in self.flumes for seg in (flume.segments or []) if seg.label]

    def flume_at(self, x: float):
        """(scene index, flume) whose bed spans x, or None."""
        for k, flume in self.flumes:
            prof = flume.profile
            if prof[:, 0].min() <= x <= prof[:, 0].max():
                return k, flume
        return None

    def crest_hint(self) -> str:
        """Where an overtopping section belongs in this scene's flumes: the first labelled segment
        wholly at or above the still-water level, as 'at: LABEL (x = ... m)'; '' if none."""
        for _, flume in self.flumes:
            for i, seg in enumerate(flume.segments or []):
                x0, x1, ylo, _ = flume.segment_span(i)
                if seg.label and ylo >= self.still_water_level and x1 > x0:
                    return f"at: {seg.label} (its seaward edge is x = {x0:g} m)"
        return ""

