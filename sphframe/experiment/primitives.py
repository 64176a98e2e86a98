"""The basic scene primitives, each a pydantic model of its own: blocks and polygons of water, walls and
tanks, and the initial velocities a body of water may start with.  Compound primitives (the flume,
``sphframe.experiment.flume``) expand into these; ``expand_scene`` lists the basic ones of a scene."""
from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import Field, model_validator

from sphframe.limits import MAX_LIST_ITEMS, StrictModel

Point = Annotated[list[float], Field(min_length=2, max_length=3, description="coordinates (m)")]
_MAX = f"{MAX_LIST_ITEMS:,}"


class _Model(StrictModel):
    """Unknown fields, NaN/inf, booleans for numbers and over-long lists are refused (limits.py)."""


# ---- scene primitives --------------------------------------------------------------------------
class RigidRotation(_Model):
    """Initial velocity of a rigid rotation about ``centre``: (u, w) = omega (-(z - zc), x - xc)."""

    type: Literal["rigid_rotation"] = "rigid_rotation"
    omega: float = Field(description="angular velocity (rad/s); > 0 counter-clockwise in the x-z plane")
    centre: Point = Field(description="centre of rotation [x, z] (m)")

    @model_validator(mode="after")
    def _plane(self):
        if len(self.centre) != 2:
            raise ValueError("rigid_rotation is 2D: give centre as [x, z] (m)")
        return self


class UniformVelocity(_Model):
    """The same initial velocity for every particle of the primitive."""

    type: Literal["uniform"] = "uniform"
    value: Point = Field(description="velocity [u, w] (m/s)")


InitialVelocity = Annotated[Union[RigidRotation, UniformVelocity], Field(discriminator="type")]
_VELOCITY = ("initial velocity of the particles, chosen by `type:` (rigid_rotation: omega rad/s about "
             "centre m; uniform: value m/s); default at rest")


class FluidBlock(_Model):
    """A rectangle (box in 3D) of water on a regular lattice of spacing dx, hydrostatic, at rest or
    with the initial ``velocity``."""

    type: Literal["fluid_block"] = "fluid_block"
    lower: Point = Field(description="lower corner (m)")
    upper: Point = Field(description="upper corner (m)")
    surface: float | None = Field(None, description="free-surface level for the hydrostatic initial "
                                  "pressure (m); default the block's top")
    velocity: InitialVelocity | None = Field(None, description=_VELOCITY)

    @model_validator(mode="after")
    def _corners(self):
        if len(self.lower) != len(self.upper):
            raise ValueError("lower and upper must have the same number of coordinates")
        for a, b in zip(self.lower, self.upper):
            if not b > a:
                raise ValueError(f"upper {self.upper} must exceed lower {self.lower} on every axis (m)")
        return self


class FluidPolygon(_Model):
    """Water filling a closed 2D polygon (lattice points inside it, clipped 0.5 dx clear of walls)."""

    type: Literal["fluid_polygon"] = "fluid_polygon"
    points: list[Point] = Field(min_length=3, description=f"polygon vertices (m); at most {_MAX}")
    surface: float | None = Field(None, description="free-surface level (m); default the polygon's top")
    velocity: InitialVelocity | None = Field(None, description=_VELOCITY)


class Wall(_Model):
    """A solid wall along a polyline; the fluid is on the LEFT when walking from point to point."""

    type: Literal["wall"] = "wall"
    points: list[Point] = Field(min_length=2, description=f"polyline vertices (m); at most {_MAX}, "
                                "consecutive ones distinct")
    closed: bool = Field(False, description="join the last point to the first")

    @model_validator(mode="after")
    def _distinct(self):
        pts = self.points + (self.points[:1] if self.closed else [])
        for i, (a, b) in enumerate(zip(pts, pts[1:])):
            if a == b:
                j = (i + 1) % len(self.points)
                raise ValueError(f"points {i} and {j} are the same point {a} (m): remove one")
        return self


class Tank(_Model):
    """An open-topped rectangular tank: left wall, bottom and right wall of a box."""

    type: Literal["tank"] = "tank"
    lower: Point = Field(description="inner lower corner (m)")
    upper: Point = Field(description="inner upper corner: top of the side walls (m)")

    def polyline(self):
        (x0, y0), (x1, y1) = self.lower[:2], self.upper[:2]
        return [[x0, y1], [x0, y0], [x1, y0], [x1, y1]]

    @model_validator(mode="after")
    def _corners(self):
        if len(self.lower) != 2 or len(self.upper) != 2:
            raise ValueError("tank is 2D: give lower and upper as [x, y] (m)")
        if not (self.upper[0] > self.lower[0] and self.upper[1] > self.lower[1]):
            raise ValueError(f"upper {self.upper} must exceed lower {self.lower} on both axes (m)")
        return self


def expand_scene(scene) -> list[tuple[int, Any]]:
    """(index in ``scene``, primitive) for every basic primitive; compound items (those with an
    ``expand()`` method, e.g. a flume) stand for the primitives they expand into."""
    out = []
    for k, item in enumerate(scene):
        parts = item.expand() if hasattr(item, "expand") else [item]
        out.extend((k, part) for part in parts)
    return out
