"""The ``flume`` scene primitive: a wave flume from its bathymetry and still-water level.

A coastal engineer describes the bed from the paddle landward, as in a drawing of the flume::

    - type: flume
      still_water_level: 3.0          # m
      segments:                        # from the paddle (x0) landward
        - {type: flat, length: 2.0}                          # m
        - {type: slope, ratio: 10, to_depth: 0.75}          # 1:10 up to the toe depth ds
        - {type: slope, ratio: 3, to_freeboard: 0.5}        # 1:3 face up to the crest Rc above SWL
        - {type: flat, length: 1.0, label: crest}

or as a ``bed`` polyline ``[[x, y], ...]`` (m).  ``expand()`` turns the flume into the primitives the
scene builder knows: ONE wall polyline (back wall behind the paddle, the bed, an end wall) walked
with the water on its left, and a fluid polygon.  Water fills the region below the still-water
level that is connected to the paddle: from the paddle landward up to the first place where the bed
reaches the still-water level (the shoreline on a beach or on the structure's face); hollows behind
a crest above the still-water level stay dry.  Trimming the flat part is a one-field change
(``segments.0.length``).
"""
from __future__ import annotations

import math
from typing import Annotated, Literal, Union

import numpy as np
from pydantic import Field, PrivateAttr, field_validator, model_validator

from sphframe.limits import MAX_LIST_ITEMS, StrictModel
from sphframe.experiment.primitives import FluidPolygon, Wall

_Point2 = Annotated[list[float], Field(min_length=2, max_length=2, description="[x, y] (m)")]

#: arcs are drawn as chords turning at most this much (degrees)
ARC_STEP_DEG = 5.0


class _Model(StrictModel):
    """Unknown fields, NaN/inf, booleans for numbers and over-long lists are refused (limits.py)."""


class _Segment(_Model):
    label: str | None = Field(None, description="a name for this segment (crest, 1:3 face, ...), used in "
                              "messages and by Flume.vertices()")


class FlatSegment(_Segment):
    """A horizontal stretch of bed."""

    type: Literal["flat"] = "flat"
    length: float = Field(gt=0.0, description="horizontal length (m)")


def _parse_ratio(value) -> float:
    """Slope as horizontal run per unit rise n (1:n); numbers are n, strings 'V:H' (e.g. '2:3')."""
    if isinstance(value, str):
        parts = value.replace(" ", "").split(":")
        try:
            v, h = (float(p) for p in parts)
        except ValueError:
            raise ValueError(f"ratio {value!r}: write it as n (for 1:n) or as 'V:H', e.g. '1:20' or '2:3'") from None
        if not (v > 0 and h > 0):
            raise ValueError(f"ratio {value!r}: both sides of V:H must be > 0")
        return h / v
    n = float(value)
    if not n > 0:
        raise ValueError(f"ratio {value!r}: n of a 1:n slope must be > 0 (use a vertical segment for a wall)")
    return n


class SlopeSegment(_Segment):
    """A plane slope 1:n (vertical:horizontal), rising or falling landward.  Give exactly one of
    ``rise``, ``length``, ``to_depth`` or ``to_freeboard`` to say where it ends."""

    type: Literal["slope"] = "slope"
    ratio: float | str = Field(description="steepness as 1:n: the number n (horizontal run per unit rise, "
                               "e.g. 10 for 1:10, -) or the string 'V:H' (e.g. '2:3')")
    rise: float | None = Field(None, description="vertical change over the slope (m), > 0 up, < 0 down")
    length: float | None = Field(None, gt=0.0, description="horizontal length of a rising slope (m)")
    to_depth: float | None = Field(None, description="end where the still-water depth is this (m), e.g. "
                                   "the toe depth ds; negative = above the still-water level")
    to_freeboard: float | None = Field(None, description="end this far above the still-water level (m), "
                                       "e.g. the crest freeboard Rc; negative = below it")

    @field_validator("ratio")
    @classmethod
    def _ratio(cls, v):
        _parse_ratio(v)
        return v

    @model_validator(mode="after")
    def _one_end(self):
        given = [n for n in ("rise", "length", "to_depth", "to_freeboard") if getattr(self, n) is not None]
        if len(given) != 1:
            which = "none" if not given else " and ".join(given)
            raise ValueError(f"a slope needs exactly one of rise, length, to_depth or to_freeboard (m) to "
                             f"say where it ends; got {which}")
        if self.rise == 0.0:
            raise ValueError("rise = 0 m: use a flat segment")
        return self

    @property
    def n(self) -> float:
        return _parse_ratio(self.ratio)


class VerticalSegment(_Segment):
    """A vertical wall face: up (height > 0, a seawall or step) or down (height < 0, e.g. the back of
    a crest into an overtopping reservoir)."""

    type: Literal["vertical"] = "vertical"
    height: float = Field(description="vertical change (m), > 0 up, < 0 down")

    @field_validator("height")
    @classmethod
    def _nonzero(cls, v):
        if v == 0.0:
            raise ValueError("height must not be 0 m: remove the segment")
        return v


class ArcSegment(_Segment):
    """A circular arc, e.g. the semicircular deflector of a recurve wall: radius 0.5, angle 180 starting
    horizontal curls the wall up and back seaward, 1 m high."""

    type: Literal["arc"] = "arc"
    radius: float = Field(gt=0.0, description="radius of the arc (m)")
    angle: float = Field(description="turning angle (degrees); > 0 turns left (up, concave towards the "
                         "water, as a recurve wall), < 0 turns right (convex, a rounded edge)")
    start_direction: float | None = Field(None, description="direction of the arc's start tangent "
                                          "(degrees from +x, counter-clockwise); default the direction "
                                          "of the previous segment")

    @field_validator("angle")
    @classmethod
    def _angle(cls, v):
        if v == 0.0 or abs(v) > 360.0:
            raise ValueError("angle must be non-zero and at most 360 degrees in magnitude")
        return v


Segment = Annotated[Union[FlatSegment, SlopeSegment, VerticalSegment, ArcSegment], Field(discriminator="type")]


_Range = Annotated[list[float], Field(min_length=2, max_length=2, description="[x_from, x_to] (m)")]


class Pump(_Model):
    """A laboratory return pump: overtopped water collected behind the structure is put back into the
    flume, so that the flume's mean level does not fall as a run goes on.

    Every step, fluid particles in the intake (an x range, or the x range of a labelled segment such
    as the ``reservoir``, below ``intake_below``) wait to be pumped; up to ``rate`` x dt of their
    volume is moved, lowest first, onto the free surface of the outlet stretch (a particle on a
    column of width dx, the lowest one or each in turn, one dx above its top particle, with that
    particle's velocity and the reference density).  Lay the outlet clear of the paddle's stroke and
    of the gauges.
    """

    intake: _Range | str = Field(description="where the pump draws from: [x_from, x_to] (m), or the "
                                 "label of a segment whose x range it is (e.g. reservoir)")
    intake_below: float | None = Field(None, description="only water below this level is drawn (m); "
                                       "default the still-water level")
    outlet: _Range = Field(description="[x_from, x_to] (m): the stretch of free surface the water is "
                           "returned onto, clear of the paddle's stroke (at least one dx long)")
    rate: float = Field(gt=0.0, description="pump capacity (m^3/s per m of flume width in 2D); water "
                        "beyond it waits in the intake")
    placement: Literal["lowest", "in_turn"] = Field(
        "lowest", description="where on the outlet each particle goes (-): 'lowest', the column whose "
        "top is lowest (in a wave field it fills the troughs: the Saville waves read 3-6 % lower, "
        "docs/records/validation.md); 'in_turn', the columns one after another")

    @model_validator(mode="after")
    def _ranges(self):
        for name in ("intake", "outlet"):
            r = getattr(self, name)
            if not isinstance(r, str) and not r[1] > r[0]:
                raise ValueError(f"pump.{name}: give [x_from, x_to] with x_to > x_from (m), not {r}")
        return self


class Flume(_Model):
    """A wave flume: back wall, bed (segments from the paddle or a polyline), end wall, and the water
    below the still-water level that is connected to the paddle."""

    type: Literal["flume"] = "flume"
    still_water_level: float = Field(description="still-water level (m)")
    x0: float = Field(0.0, description="x of the paddle face at rest, where the segments start (m)")
    bed_level: float = Field(0.0, description="vertical coordinate of the bed at the paddle (m) "
                             "(segments only)")
    segments: list[Segment] | None = Field(None, min_length=1, description="the bed from the paddle "
                                           "landward: flat, slope, vertical and arc segments (at most "
                                           "10,000 bed vertices, an arc counting one per 5 degrees)")
    bed: list[_Point2] | None = Field(None, min_length=2, description="the bed as a polyline [[x, y], ...] "
                                      "(m) walked landward, starting at or behind x0 (at most 10,000 "
                                      "points)")
    behind_paddle: float | None = Field(None, ge=0.0, description="length of flat bed behind the paddle's "
                                        "rest position (m), more than the paddle's backward excursion "
                                        "(half stroke); default the depth at the paddle (segments only)")
    back_wall: bool = Field(True, description="close the flume with a vertical wall at its seaward end, "
                            "behind the paddle")
    end_wall: bool = Field(True, description="close the flume with a vertical wall at its landward end")
    wall_top: float | None = Field(None, description="top of the back and end walls (m); default the "
                                   "highest of the still-water level and the bed, plus half the depth "
                                   "at the paddle")
    pump: Pump | None = Field(None, description="return the overtopped water to the flume as a "
                              "laboratory pump does (intake, outlet, rate); default none: the water "
                              "stays where it falls")
    _cache: tuple | None = PrivateAttr(None)

    # ---- validation --------------------------------------------------------------------------------
    @model_validator(mode="after")
    def _check(self):
        if (self.segments is None) == (self.bed is None):
            raise ValueError("give the bathymetry either as segments (from the paddle landward) or as a "
                             "bed polyline [[x, y], ...], not both and not neither")
        if self.bed is not None:
            for name in ("behind_paddle",):
                if getattr(self, name) is not None:
                    raise ValueError(f"{name} applies to segments only: with a bed polyline start the "
                                     f"polyline behind x0 instead")
        self._build()  # raises ValueError with the field and the fix
        if self.pump is not None:
            self._check_pump()
        return self

    def _check_pump(self):
        (i0, i1), (o0, o1) = self.pump_ranges()
        water = self.water_polygon[:, 0]
        if o0 < water.min() or o1 > water.max():
            raise ValueError(f"pump.outlet [{o0:g}, {o1:g}] m is not over the still water "
                             f"({water.min():g} to {water.max():g} m): move it seaward of the shoreline")
        if o0 < i1 and i0 < o1:
            raise ValueError(f"pump.outlet [{o0:g}, {o1:g}] m overlaps the intake [{i0:g}, {i1:g}] m: "
                             f"return the water away from where it is drawn")

    def pump_ranges(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """The pump's intake and outlet x ranges (m), a segment label resolved to its x range."""
        intake = self.pump.intake
        if isinstance(intake, str):
            labels = [seg.label for seg in self.segments or []]
            if intake not in labels:
                known = ", ".join(repr(x) for x in labels if x) or "none"
                raise ValueError(f"pump.intake: no segment is labelled {intake!r} (labels: {known}): "
                                 f"label the reservoir's segment or give [x_from, x_to] (m)")
            intake = list(self.segment_span(labels.index(intake))[:2])
            if not intake[1] > intake[0]:
                raise ValueError(f"pump.intake: segment {self.pump.intake!r} has no horizontal extent: "
                                 f"give [x_from, x_to] (m)")
        return (float(intake[0]), float(intake[1])), (float(self.pump.outlet[0]), float(self.pump.outlet[1]))

    def _label(self, k: int) -> str:
        seg = self.segments[k]
        return f"segments.{k} ({seg.label or seg.type})"

    # ---- geometry --------------------------------------------------------------------------------
    def _segment_points(self):
        """Bed vertices from the paddle foot landward, with the index of the segment ending at each."""
        swl = self.still_water_level
        x, y = self.x0, self.bed_level
        pts = [(x, y)]
        owner = [-1]
        heading = 0.0  # direction of travel (rad)
        for k, seg in enumerate(self.segments):
            if seg.type == "flat":
                x += seg.length
                heading = 0.0
                pts.append((x, y))
                owner.append(k)
            elif seg.type == "slope":
                n = seg.n
                if seg.rise is not None:
                    rise = seg.rise
                elif seg.length is not None:
                    rise = seg.length / n
                elif seg.to_depth is not None:
                    rise = (swl - seg.to_depth) - y
                else:
                    rise = (swl + seg.to_freeboard) - y
                if abs(rise) < 1e-12:
                    raise ValueError(f"{self._label(k)}: the bed is already at that level (y = {y:g} m): "
                                     f"remove the segment or change its end")
                x += abs(rise) * n
                y += rise
                heading = math.atan2(rise, abs(rise) * n)
                pts.append((x, y))
                owner.append(k)
            elif seg.type == "vertical":
                y += seg.height
                heading = math.copysign(0.5 * math.pi, seg.height)
                pts.append((x, y))
                owner.append(k)
            else:  # arc
                start = math.radians(seg.start_direction) if seg.start_direction is not None else heading
                turn = math.radians(seg.angle)
                side = 1.0 if turn > 0 else -1.0  # centre on the left (turning left) or right
                cx = x - side * seg.radius * math.sin(start)
                cy = y + side * seg.radius * math.cos(start)
                m = max(2, int(math.ceil(abs(seg.angle) / ARC_STEP_DEG)))
                for j in range(1, m + 1):
                    a = start + turn * j / m
                    px = cx + side * seg.radius * math.sin(a)
                    py = cy - side * seg.radius * math.cos(a)
                    pts.append((px, py))
                    owner.append(k)
                x, y = pts[-1]
                heading = start + turn
        return np.asarray(pts, float), owner

    def _build(self):
        swl = self.still_water_level
        if self.segments is not None:
            prof, _ = self._segment_points()
            depth0 = swl - self.bed_level
            if not depth0 > 0:
                raise ValueError(f"still_water_level {swl:g} m must lie above bed_level {self.bed_level:g} "
                                 f"m (the bed at the paddle): raise still_water_level or lower bed_level")
            behind = self.behind_paddle if self.behind_paddle is not None else depth0
            if behind > 0:
                prof = np.vstack([[self.x0 - behind, self.bed_level], prof])
            foot = 1 if behind > 0 else 0  # index of the paddle foot in prof
        else:
            prof = np.asarray(self.bed, float)
            if prof[0, 0] > self.x0:
                raise ValueError(f"bed starts at x = {prof[0, 0]:g} m, landward of the paddle x0 = "
                                 f"{self.x0:g} m: start the polyline behind x0 by more than the paddle's "
                                 f"half stroke")
            # insert the paddle foot: the bed under x0 on the first segment spanning it
            foot = None
            for i in range(len(prof) - 1):
                (xa, ya), (xb, yb) = prof[i], prof[i + 1]
                if xa <= self.x0 <= xb and xb > xa:
                    yf = ya + (yb - ya) * (self.x0 - xa) / (xb - xa)
                    if self.x0 == xa:
                        foot = i
                    elif self.x0 == xb:
                        foot = i + 1
                    else:
                        prof = np.vstack([prof[: i + 1], [[self.x0, yf]], prof[i + 1:]])
                        foot = i + 1
                    break
            if foot is None:
                raise ValueError(f"bed never passes under the paddle x0 = {self.x0:g} m: make the polyline "
                                 f"run landward across x0")
            depth0 = swl - prof[foot, 1]
            if not depth0 > 0:
                raise ValueError(f"the bed under the paddle (y = {prof[foot, 1]:g} m) is not below "
                                 f"still_water_level {swl:g} m: raise still_water_level")
        _check_simple(prof)
        # water: from the paddle foot landward until the bed first reaches the still-water level
        water = [(self.x0, swl), tuple(prof[foot])]
        shore = None
        for i in range(foot, len(prof) - 1):
            (xa, ya), (xb, yb) = prof[i], prof[i + 1]
            if yb >= swl:
                s = (swl - ya) / (yb - ya)
                shore = (xa + s * (xb - xa), swl)
                water.append(shore)
                break
            water.append((xb, yb))
        if shore is None:
            if not self.end_wall:
                raise ValueError("the bed never rises to the still-water level, so the water would run "
                                 "off the landward end: set end_wall: true or end the bed above the "
                                 "still-water level")
            water.append((prof[-1, 0], swl))
        water = np.asarray(water, float)
        area = 0.5 * abs(np.dot(water[:, 0], np.roll(water[:, 1], -1)) - np.dot(water[:, 1], np.roll(water[:, 0], -1)))
        if not area > 0:
            raise ValueError("the flume holds no water below the still-water level: check the bed and "
                             "still_water_level")
        top = self.wall_top
        if top is None:
            top = max(swl, float(prof[:, 1].max())) + 0.5 * depth0
        if not top > swl:
            raise ValueError(f"wall_top = {top:g} m must lie above the still-water level {swl:g} m")
        wall = prof
        if self.back_wall:
            if not top > prof[0, 1]:
                raise ValueError(f"wall_top = {top:g} m is below the bed's seaward end (y = {prof[0, 1]:g} m): "
                                 f"raise wall_top or set back_wall: false")
            wall = np.vstack([[prof[0, 0], top], wall])
        if self.end_wall:
            if not top > prof[-1, 1]:
                raise ValueError(f"wall_top = {top:g} m is below the bed's landward end (y = "
                                 f"{prof[-1, 1]:g} m): raise wall_top or set end_wall: false")
            wall = np.vstack([wall, [prof[-1, 0], top]])
        self._cache = (prof, _merge_collinear(wall), water, shore, depth0)

    # ---- public helpers ----------------------------------------------------------------------------
    @property
    def profile(self) -> np.ndarray:
        """Bed vertices (n, 2) from the seaward end (behind the paddle) landward (m)."""
        return self._cache[0].copy()

    @property
    def wall_polyline(self) -> np.ndarray:
        """The single wall polyline: back wall, bed, end wall, water on its left (m)."""
        return self._cache[1].copy()

    @property
    def water_polygon(self) -> np.ndarray:
        """The still water's outline (m): paddle face, bed up to the shoreline, still-water level."""
        return self._cache[2].copy()

    @property
    def shoreline(self) -> float | None:
        """x where the bed first reaches the still-water level (m); None if it never does."""
        s = self._cache[3]
        return None if s is None else float(s[0])

    @property
    def depth_at_paddle(self) -> float:
        return float(self._cache[4])

    def vertices(self) -> list[tuple[str, float, float]]:
        """(label, x, y) of the end of every segment (segments only), labels default to the type."""
        if self.segments is None:
            return [(f"bed.{i}", float(x), float(y)) for i, (x, y) in enumerate(self.bed)]
        pts, owner = self._segment_points()
        ends = {k: (float(x), float(y)) for (x, y), k in zip(pts, owner) if k >= 0}
        return [(seg.label or seg.type, *ends[k]) for k, seg in enumerate(self.segments)]

    def segment_span(self, k: int) -> tuple[float, float, float, float]:
        """(x_from, x_to, y_low, y_high) of segment ``k`` (segments only): the x range and the
        levels it spans (m)."""
        pts, owner = self._segment_points()
        idx = [i for i, o in enumerate(owner) if o == k]
        run = pts[[idx[0] - 1] + idx]
        return (float(run[:, 0].min()), float(run[:, 0].max()), float(run[:, 1].min()),
                float(run[:, 1].max()))

    def expand(self):
        """The primitives this flume stands for: [Wall, FluidPolygon]."""
        return [Wall(points=self.wall_polyline.tolist()),
                FluidPolygon(points=self.water_polygon.tolist(), surface=self.still_water_level)]


def _merge_collinear(pts: np.ndarray) -> np.ndarray:
    """Drop vertices between collinear segments going the same way (even wall-particle spacing)."""
    out = [pts[0]]
    for i in range(1, len(pts) - 1):
        a, b, c = out[-1], pts[i], pts[i + 1]
        u, v = b - a, c - b
        cross = u[0] * v[1] - u[1] * v[0]
        if abs(cross) <= 1e-12 * max(np.hypot(*u) * np.hypot(*v), 1e-30) and np.dot(u, v) > 0:
            continue
        out.append(b)
    out.append(pts[-1])
    return np.asarray(out, float)


def _check_simple(prof: np.ndarray) -> None:
    """The bed must be finite, at most MAX_LIST_ITEMS vertices, and must not cross itself nor double
    back on a zero-length segment."""
    if len(prof) > MAX_LIST_ITEMS:
        raise ValueError(f"the bed has {len(prof):,} vertices (arcs count one per {ARC_STEP_DEG:g} degrees); "
                         f"at most {MAX_LIST_ITEMS:,} are allowed: use fewer segments")
    if not np.isfinite(prof).all():
        raise ValueError("the bed reaches beyond the range of floating-point numbers (m): check the "
                         "segments' lengths, ratios and radii")
    seg = np.diff(prof, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    if np.any(lengths <= 1e-12):
        i = int(np.argmin(lengths))
        raise ValueError(f"bed has two equal consecutive points at {prof[i].tolist()} m: remove one")
    a, b = prof[:-1], prof[1:]
    for i in range(len(a) - 2):
        hit = _segments_cross(a[i], b[i], a[i + 2:], b[i + 2:])
        if hit.any():
            j = i + 2 + int(np.argmax(hit))
            raise ValueError(f"bed crosses itself: the segment {a[i].round(4).tolist()}-"
                             f"{b[i].round(4).tolist()} m meets {a[j].round(4).tolist()}-"
                             f"{b[j].round(4).tolist()} m: fix the segments")


def _segments_cross(a, b, c, d):
    """Whether segment ab properly crosses each segment cd (c, d: (m, 2) arrays)."""
    def orient(p, q, r):
        (px, py), (qx, qy), (rx, ry) = (np.moveaxis(np.asarray(v), -1, 0) for v in (p, q, r))
        return (qx - px) * (ry - py) - (qy - py) * (rx - px)

    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    return (o1 * o2 < 0) & (o3 * o4 < 0)
