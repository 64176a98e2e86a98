"""Experiments as data: pydantic models, loading from YAML/TOML, overrides and readable errors.

The experiment model is assembled from the plugin registry: each family's field is a union of the
installed plugins' config models, discriminated by ``type``.  ``experiment_model()`` returns that
model (cached per registry); ``load_experiment(path, overrides)`` reads, overrides and validates.
"""
from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import yaml
from pydantic import (AfterValidator, BaseModel, Field, PrivateAttr, ValidationError, create_model,
                      field_validator, model_validator)

from sphframe.errors import ExperimentError, PluginBuildError  # noqa: F401  (re-exported: sphframe.experiment.config.ExperimentError)
from sphframe.limits import MAX_FILE_BYTES, MAX_LIST_ITEMS, StrictModel, check_sampling
from sphframe.registry import Registry, autoload_hint, get_registry
from sphframe.experiment.files import (  # noqa: F401  (re-exported: reading and overriding experiments)
    TERM_SHORTHANDS, apply_override, load_yaml, read_file)
from sphframe.experiment.flume import Flume
from sphframe.experiment.geometry import SceneGeometry
from sphframe.experiment.presets import DEFAULT_PRESET, PRESETS, apply_preset
from sphframe.experiment.primitives import (  # noqa: F401  (re-exported: the scene's models)
    FluidBlock, FluidPolygon, InitialVelocity, Point, RigidRotation, Tank, UniformVelocity, Wall, expand_scene)

_MAX = f"{MAX_LIST_ITEMS:,}"


class _Model(StrictModel):
    """Unknown fields, NaN/inf, booleans for numbers and over-long lists are refused (limits.py)."""


# ---- scene: its primitives own their models (sphframe.experiment.primitives, .flume) ---------------
SceneItem = Annotated[Union[FluidBlock, FluidPolygon, Wall, Tank, Flume], Field(discriminator="type")]


# ---- run settings --------------------------------------------------------------------------------
class Domain(_Model):
    lower: Point = Field(description="lower corner of the computational box (m)")
    upper: Point = Field(description="upper corner of the computational box (m)")


class TimeSettings(_Model):
    end: float = Field(gt=0.0, description="simulated end time (s)")
    output_interval: float = Field(0.1, gt=0.0, description="interval between particle snapshots (s); "
                                   "at least 1e-6 s and at most 1e7 snapshots over `end`")
    max_steps: int | None = Field(None, gt=0, description="stop after this many steps (-)")

    @model_validator(mode="after")
    def _sampling(self):
        check_sampling("time.output_interval", self.output_interval, self.end)
        return self


class Stability(_Model):
    density_min: float = Field(0.8, gt=0.0, lt=1.0, description="lowest allowed rho/rho0 (-)")
    density_max: float = Field(1.2, gt=1.0, description="highest allowed rho/rho0 (-)")
    check_every: int = Field(1, ge=1, le=5, description="check for blow-up every this many steps "
                             "(-); at most 5: a wall crossing is seen while the particle is dx/2 to "
                             "3dx/2 behind the wall, which it passes in about 10 steps")
    lost_particles: Literal["stop", "remove"] = Field(
        "stop", description="a fluid particle that crosses a wall or leaves the domain: 'stop' the run "
        "with a diagnostic, or 'remove' it (SPHysics/DualSPHysics practice: the run goes on, each "
        "removal is logged in the output's `lost` table and the fluid mass drops by its mass)")
    max_lost_fraction: float = Field(
        1.0e-3, ge=0.0, le=1.0, description="with lost_particles: remove, stop once more than this "
        "fraction of the fluid particles has been removed (-)")
    # early warnings (sphframe/run/monitor.py; levels and how they were measured: docs/stability.md)
    monitor_every: int = Field(10, ge=0, description="evaluate the early-warning monitor every this "
                               "many steps (-); 0 = off.  Each quantity past its level prints one "
                               "warning line, once, and is kept in the output's `warnings` table")
    warn_density: float = Field(0.08, gt=0.0, description="warn when max |rho/rho0 - 1| over the fluid "
                                "exceeds this (-); impacts in completed runs reach about 1.5 / "
                                "sound_speed_coefficient (0.076 in the dam break at 20, 0.092 on Saville's "
                                "seawall at 16): raise it at a lower coefficient (docs/stability.md)")
    warn_pair_distance: float = Field(0.0, ge=0.0, description="warn when two fluid particles come "
                                      "closer than this many dx (dx; 0.5 is the classifier's clump level); "
                                      "default 0 = never: every run of the stability maps, stable ones and "
                                      "still water included, came closer than 0.5 dx (docs/stability.md)")
    warn_wall_distance: float = Field(0.1, ge=0.0, description="a fluid particle closer than this many "
                                      "dx to a wall counts as near it (dx): to the wall line for "
                                      "repulsive walls, to the nearest wall particle for fluid-like "
                                      "(dynamic) walls")
    warn_wall_count: int = Field(1, ge=1, description="warn when at least this many fluid particles are "
                                 "near a wall (particles)")
    warn_energy_growth: float = Field(0.2, gt=0.0, description="warn when the fluid's energy (kinetic + "
                                      "potential + elastic) has grown by more than this fraction of its "
                                      "initial budget, the potential energy above its lowest particle plus "
                                      "the kinetic energy (-); not checked in scenes with wavemakers")
    warnings_as_errors: bool = Field(False, description="stop the run at the first early warning, as a "
                                     "failed run whose message is the warning")


class Perturbation(_Model):
    """A reproducible random displacement of the initial fluid lattice, for ensembles of runs that differ
    only by it (``sphframe sweep --grid perturbation.seed=1,2,3,4,5``): each fluid particle moves by a
    uniform random amount in [-fraction dx, fraction dx] along each axis, drawn from numpy's default
    generator with ``seed``.  Seed 0 is the unperturbed lattice, bit for bit."""

    seed: int = Field(0, ge=0, le=2**63 - 1, description="random seed (-); 0 = no perturbation")
    fraction: float = Field(0.05, gt=0.0, le=0.25, description="largest displacement along each axis, as a "
                            "fraction of dx (-); at most 0.25, so that the fluid keeps at least dx/4 from the "
                            "walls it starts dx/2 from")


class Relaxation(_Model):
    """Initial settling by kinetic damping: for t < duration, fluid velocities are multiplied by
    exp(-dt / time_scale) after every step, so the particles find their equilibrium next to the
    walls before the free run.  The damped interval is part of the simulated time."""

    duration: float = Field(0.0, ge=0.0, description="length of the damped settling phase (s); 0 = off")
    time_scale: float | None = Field(None, gt=0.0, description="damping time scale (s); default duration/10")


class Output(_Model):
    path: str | None = Field(None, description="HDF5 output file; default '<name>.h5' next to the "
                             "experiment file.  A relative path written in the file is taken from the "
                             "experiment file's folder; given on the command line (--set output.path=), "
                             "from the working directory, as -o is")

    @field_validator("path")
    @classmethod
    def _path(cls, v):
        if v is not None and "\x00" in v:
            raise ValueError("a file path cannot hold a NUL character (\\0): remove it")
        return v

    overwrite: bool = Field(False, description="replace an existing output file")
    snapshots: bool = Field(True, description="write particle snapshots")


class Checkpoint(_Model):
    """Restart files: the full state of the run, written beside its output as ``<stem>.ckpt.h5``
    (replaced atomically each time), from which ``sphframe run EXP --resume`` continues bit for bit.
    A run with this section also writes one when it stops by SIGTERM or SIGINT; with neither
    interval set, that is the only time it writes one."""

    interval: float | None = Field(None, gt=0.0, description="simulated time between checkpoints (s); "
                                   "default none")
    wall_interval: float | None = Field(None, gt=0.0, description="wall-clock time between checkpoints "
                                        "(s); default none")


_NAME_CHARS = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.")


def _plain_name(name: str) -> str:
    """The output file is '<name>.h5' next to the experiment file: a plain file stem only."""
    if not set(name) <= _NAME_CHARS or name[:1] in (".", "-"):
        raise ValueError(f"{name!r} is not a plain file name: use letters, digits, _ - and . only, "
                         f"not starting with . or - (the output file is '<name>.h5' next to the "
                         f"experiment file; set output.path to write elsewhere)")
    return name


_BASE_FIELDS: dict[str, Any] = dict(
    name=(Annotated[str, AfterValidator(_plain_name)],
          Field(min_length=1, max_length=100, description="experiment name: the output file is "
                "'<name>.h5' next to the experiment file, so letters, digits, _ - . only (1-100 "
                "characters, not starting with . or -)")),
    preset=(str, Field(DEFAULT_PRESET, description="the physics preset the experiment starts from (the fields "
                       "the file sets itself win): " + ", ".join(PRESETS) + "; `sphframe presets` gives each "
                       "one's settings and evidence")),
    dim=(Literal[2, 3], Field(2, description="spatial dimension (-)")),
    dx=(float, Field(gt=0.0, description="initial particle spacing (m); a scene estimated at more than "
                     "20 million particles (about 550 bytes each) is refused before it is built")),
    h_factor=(float, Field(0.92, gt=0.5, lt=2.0,
                           description="smoothing length h = h_factor * sqrt(dim) * dx (-); SPHysics 0.92")),
    rho0=(float, Field(1000.0, gt=0.0, description="reference density (kg/m^3)")),
    gamma=(float, Field(7.0, ge=1.0, description="Tait exponent (-)")),
    sound_speed_coefficient=(float, Field(10.0, ge=1.0, le=100.0,
                                          description="c0 = coefficient * sqrt(g * depth) (-); 10-40")),
    sound_speed=(float | None, Field(None, gt=0.0, description="artificial speed of sound c0 (m/s); "
                                     "overrides sound_speed_coefficient")),
    depth=(float | None, Field(None, gt=0.0, description="reference water depth for c0 and the "
                               "wall force (m); default the deepest water of the scene")),
    still_water_level=(float | None, Field(None, description="still-water level (m); default the "
                                           "highest fluid surface")),
    gravity=(Point, Field([0.0, -9.81], description="gravitational acceleration (m/s^2)")),
    xsph_epsilon=(float, Field(0.0, ge=0.0, le=1.0,
                               description="XSPH coefficient (-); 0 as in the paper (0.5 was unstable near walls)")),
    density_diffusion=(float, Field(0.0, ge=0.0, le=1.0, description="delta-SPH density diffusion "
                       "coefficient delta (-), hydrostatic part removed (Fourtakas et al. 2019); 0 = off "
                       "(the paper), 0.1 usual")),
    shepard_every=(int, Field(0, ge=0, description="apply the Shepard density filter every N steps "
                              "(-); 0 = off, SPHysics uses about 30")),
    fast_math=(bool, Field(False, description="compile the pair loop with fast-math (FMA contraction, "
               "reassociation): about 1.4x faster pair loop, results no longer bit-identical to the strict "
               "float64 default (accuracy cost: docs/records/performance.md)")),
    neighbour_skin=(float, Field(0.1, ge=0.0, le=1.0, description="Verlet-list skin as a fraction of the "
                    "kernel support (-): pairs within support (1 + skin) are listed and the list is rebuilt "
                    "once a particle has moved skin/2 supports; 0 = rebuild at every evaluation")),
    fluid_layout=(Literal["centred", "sphysics"], Field("centred", description="fluid lattice: 'centred' "
                  "puts particles at cell centres, dx/2 from the walls and dx/2 below the surface (each "
                  "particle stands for its cell's volume); 'sphysics' as SPHysics does, dx from every wall "
                  "(paddles included) with the top layer on the surface")),
    resort_every=(int, Field(20, ge=1, description="re-sort particle memory by cell at the first "
                             "neighbour-list rebuild N steps after the last sort (-)")),
    domain=(Domain | None, Field(None, description="computational box (m); default the scene's box with "
                                 "margins; at most 50 million neighbour-search cells of side "
                                 "2 h (1 + neighbour_skin)")),
    scene=(list[SceneItem], Field(min_length=1, description=f"geometry primitives (at most {_MAX})")),
    time=(TimeSettings, Field(description="run length and output interval")),
    relaxation=(Relaxation, Field(default_factory=Relaxation, description="initial settling phase")),
    perturbation=(Perturbation, Field(default_factory=Perturbation, description="random displacement of the "
                  "initial fluid lattice, for ensembles (default none)")),
    stability=(Stability, Field(default_factory=Stability, description="blow-up detection")),
    output=(Output, Field(default_factory=Output, description="HDF5 output")),
    checkpoint=(Checkpoint | None, Field(None, description="restart files for --resume (default off)")),
)

_DEFAULTS = {"kernel": "quadratic", "viscosity": "sps", "boundary": "repulsive",
             "integrator": "predictor_corrector"}


def _union(models):
    if len(models) == 1:
        return models[0]
    return Annotated[Union[tuple(models)], Field(discriminator="type")]


_MODELS: dict[int, type[BaseModel]] = {}

#: plugin families an experiment lists (family -> experiment field)
LIST_FAMILIES = {"wavemaker": "wavemakers", "probe": "probes", "term": "terms"}
_LIST_NOTES = {"term": "; extra terms of the equations, composed into the pair loop in this order "
               "after those implied by density_diffusion and xsph_epsilon (docs/plugins.md)"}


def experiment_model(registry: Registry | None = None) -> type[BaseModel]:
    """The pydantic Experiment model for the installed plugins."""
    registry = registry or get_registry()
    key = id(registry), tuple((f, tuple(registry.names(f))) for f in registry.plugins)
    cached = _MODELS.get(hash(key))
    if cached is not None:
        return cached
    fields = dict(_BASE_FIELDS)
    for family, default in _DEFAULTS.items():
        models = registry.config_models(family)
        if not models:
            raise ExperimentError(f"no {family} plugin is installed")
        default_model = registry.get(family, default).Config if default in registry.names(family) else models[0]
        fields[family] = (_union(models), Field(default_factory=default_model,
                                                description=f"{family} plugin, chosen by `type:`"))
    for family, key_name in LIST_FAMILIES.items():
        models = registry.config_models(family)
        item = _union(models) if models else dict
        fields[key_name] = (list[item], Field(default_factory=list,
                                              description=f"{family} plugins (at most {_MAX})"
                                              + _LIST_NOTES.get(family, "")))
    model = create_model("Experiment", __base__=ExperimentBase, **fields)
    _MODELS[hash(key)] = model
    return model


def term_configs(exp, registry: Registry | None = None) -> list:
    """The experiment's terms, in the order they enter the pair loop: those the top-level shorthands
    imply (``density_diffusion: delta`` -> ``{type: density_diffusion, delta: ...}``, ``xsph_epsilon:
    e`` -> ``{type: xsph, epsilon: ...}``, when non-zero), then the ``terms`` list."""
    registry = registry or get_registry()
    implied = []
    for field_name, (term_type, option) in TERM_SHORTHANDS.items():
        value = getattr(exp, field_name)
        if value:
            cls = registry.get("term", term_type)
            implied.append(cls.Config(type=term_type, **{option: value}))
    return implied + list(exp.terms)


class ExperimentBase(_Model):
    """Cross-field checks shared by every experiment model."""

    _source_path: Path | None = PrivateAttr(None)
    _output_from_command_line: bool = PrivateAttr(False)

    @model_validator(mode="after")
    def _consistent(self):
        dim = self.dim
        if len(self.gravity) != dim:
            raise ValueError(f"gravity has {len(self.gravity)} components; dim is {dim}: give {dim}")
        if self.sound_speed is None and not any(self.gravity):
            raise ValueError("gravity is zero, so c0 = coefficient sqrt(g depth) vanishes: give sound_speed (m/s)")
        if dim == 3:
            raise ValueError("dim: 3 is not available yet in the scene builder (the loops are "
                             "dimension-generic; scenes are 2D): use dim: 2")
        primitives = expand_scene(self.scene)
        for k, item in primitives:
            pts = getattr(item, "points", None) or [getattr(item, "lower"), getattr(item, "upper")]
            for p in pts:
                if len(p) != dim:
                    raise ValueError(f"scene.{k} ({self.scene[k].type}) has a point {p} with {len(p)} "
                                     f"coordinates; dim is {dim}")
            vel = getattr(item, "velocity", None)
            if vel is not None and vel.type == "uniform" and len(vel.value) != dim:
                raise ValueError(f"scene.{k} ({self.scene[k].type}) velocity.value {vel.value} has "
                                 f"{len(vel.value)} components; dim is {dim}")
        if not any(item.type in ("fluid_block", "fluid_polygon") for _, item in primitives):
            raise ValueError("scene has no fluid: add a fluid_block, fluid_polygon or flume")
        # resolution: every fluid primitive must be at least 2 particles thick
        for k, item in primitives:
            if item.type == "fluid_block":
                thin = min(b - a for a, b in zip(item.lower, item.upper))
                if thin < 2.0 * self.dx:
                    raise ValueError(f"dx = {self.dx} m is too coarse for scene.{k} (fluid_block "
                                     f"{thin:g} m thick): use dx <= {thin / 2:g} m")
        if self.domain is not None:
            for a, b in zip(self.domain.lower, self.domain.upper):
                if not b > a:
                    raise ValueError("domain.upper must exceed domain.lower on every axis")
        self._check_probes()
        self._check_terms()
        return self

    def _check_terms(self):
        """A built-in term is given once: by its top-level field or in ``terms``, not both."""
        for field_name, (term_type, option) in TERM_SHORTHANDS.items():
            if not getattr(self, field_name):
                continue
            for k, term in enumerate(self.terms):
                kind = term.get("type") if isinstance(term, dict) else getattr(term, "type", None)
                if kind == term_type:
                    raise ValueError(f"{field_name} = {getattr(self, field_name)} and terms.{k} (type "
                                     f"{term_type}) both ask for the same term: keep one (the field "
                                     f"is short for terms: [{{type: {term_type}, {option}: ...}}])")

    def _check_probes(self):
        """Sampling bounds (limits.py) and names usable as the output's /probes/<name> dataset."""
        for k, probe in enumerate(self.probes):
            get = probe.get if isinstance(probe, dict) else lambda key: getattr(probe, key, None)
            interval, name = get("interval"), get("name")
            if isinstance(interval, (int, float)):
                check_sampling(f"probes.{k}.interval", interval, self.time.end)
            if isinstance(name, str) and (not name.strip() or "/" in name or name in (".", "..")):
                raise ValueError(f"probes.{k}.name {name!r}: names the probe's time series in the "
                                 f"output file: give a non-empty name without '/'")
        self._place_probes()

    def _place_probes(self):
        """Each probe config with a ``check_placement(scene)`` hook checks where it stands against
        the scene's geometry (sphframe.experiment.geometry) and may complete itself from it."""
        scene = None
        for k, probe in enumerate(self.probes):
            check = getattr(probe, "check_placement", None)
            if not callable(check):
                continue
            if scene is None:
                scene = SceneGeometry(self)
            label = f"probes.{k} (type {getattr(probe, 'type', '?')})"
            try:
                placed = check(scene)
            except ValueError as exc:
                raise ValueError(f"{label}: {exc}") from None
            except Exception as exc:  # a bug in a probe plugin's check: say whose
                raise ValueError(f"{label}: its placement check failed ({type(exc).__name__}: {exc}); "
                                 f"report it to the probe plugin's author or remove the probe") from None
            if placed is not None:
                self.probes[k] = placed

    @property
    def h(self) -> float:
        return self.h_factor * math.sqrt(self.dim) * self.dx


_UNION_FIELDS = {"kernel", "viscosity", "boundary", "integrator", "wavemakers", "probes", "terms", "scene",
                 "segments", "velocity"}


def _readable_loc(loc) -> str:
    """Drop the discriminator tag pydantic inserts after a union field: viscosity.sps.cs -> viscosity.cs
    (type sps)."""
    parts, tag = [], None
    i = 0
    loc = list(loc)
    while i < len(loc):
        parts.append(str(loc[i]))
        is_union = loc[i] in _UNION_FIELDS or (i > 0 and loc[i - 1] in _UNION_FIELDS and isinstance(loc[i], int))
        nxt = loc[i + 1] if i + 1 < len(loc) else None
        if is_union and isinstance(nxt, str) and not (loc[i] in ("wavemakers", "probes", "terms", "scene")):
            tag = nxt
            i += 1
        i += 1
    text = ".".join(parts) or "(top level)"
    return f"{text} (type {tag})" if tag else text


MAX_ERRORS_SHOWN = 20  #: invalid fields listed one per line; the rest are counted


def format_errors(exc: ValidationError, source: str = "experiment") -> str:
    lines = [f"{source}: {exc.error_count()} invalid field(s):"]
    errors = exc.errors(include_url=False)
    for err in errors[:MAX_ERRORS_SHOWN]:
        loc = tuple(err["loc"]) + tuple(err.get("ctx", {}).get("path", ()))  # a list too long
        if not loc and err["type"] == "value_error":  # a cross-field check: its message names the fields
            lines.append(f"  {_error_message(err)}")
            continue
        lines.append(f"  {_readable_loc(loc)}: {_error_message(err)}")
    if len(errors) > MAX_ERRORS_SHOWN:
        lines.append(f"  ... and {len(errors) - MAX_ERRORS_SHOWN} more")
    return "\n".join(lines)


def _error_message(err) -> str:
    if err["type"] == "missing":
        return "required field is missing: add it"
    if err["type"] == "extra_forbidden":
        return "unknown field: remove it or check its spelling (see `sphframe schema`)"
    if err["type"] == "union_tag_not_found":
        return "needs a `type:` naming the plugin (see `sphframe plugins`)"
    if err["type"] == "union_tag_invalid" and "velocity" in err["loc"]:  # not a plugin family
        return f"unknown type {err.get('ctx', {}).get('tag')!r}; use 'rigid_rotation' or 'uniform'"
    if err["type"] == "union_tag_invalid":
        ctx = err.get("ctx", {})
        return (f"unknown type {ctx.get('tag')!r}; installed: {ctx.get('expected_tags')} "
                f"(see `sphframe plugins`){autoload_hint()}")
    if err["type"] == "value_error":  # a validator's own message names the fix
        return err["msg"].removeprefix("Value error, ")
    if err["type"] == "too_long_list":
        ctx = err["ctx"]
        return f"has {ctx['n']} items; at most {ctx['limit']} are allowed (see 'Input limits', docs/output.md)"
    spelled_bool = err.get("input") in ("true", "false")  # limits.spell_booleans
    if err["type"] in ("float_parsing", "int_parsing", "literal_error") and spelled_bool:
        return f"{err['input']} is a boolean, not a number: write a number"
    return err["msg"]


def validate(data: dict, source: str = "experiment", registry: Registry | None = None):
    """The experiment ``data`` (a file's fields after ``--set``) started from its preset and validated."""
    model = experiment_model(registry)
    if not isinstance(data.get("preset", DEFAULT_PRESET), str) or data.get("preset", DEFAULT_PRESET) not in PRESETS:
        raise ExperimentError(f"{source}: 1 invalid field(s):\n  preset: unknown preset {data.get('preset')!r}; "
                              f"choose one of {', '.join(PRESETS)} (`sphframe presets`)")
    data = apply_preset(data)
    for family, default in _DEFAULTS.items():  # a plugin section without `type:` means the default
        section = data.get(family)
        if isinstance(section, dict) and "type" not in section:
            data = {**data, family: {"type": default, **section}}
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ExperimentError(format_errors(exc, source)) from None
    except RecursionError:  # data built in Python (make_experiment) may nest deeper than a file
        raise ExperimentError(f"{source}: lists or sections nested too deeply") from None


def load_experiment(path: str | Path, overrides: list[str] | tuple = (), registry=None):
    data = read_file(path)
    for assignment in overrides:
        apply_override(data, assignment)
    exp = validate(data, str(path), registry)
    exp._source_path = Path(path)
    # an output path given with --set is a command-line path: relative to the working directory
    exp._output_from_command_line = any(a.split("=", 1)[0].strip().rstrip("+") in ("output", "output.path")
                                        for a in overrides)
    return exp


def make_experiment(registry: Registry | None = None, **fields):
    """Build an experiment in Python: ``make_experiment(name=..., dx=..., scene=[...], ...)``."""
    data = json.loads(json.dumps(fields, default=lambda o: o.model_dump() if hasattr(o, "model_dump") else o))
    return validate(data, "experiment", registry)


def schema(registry: Registry | None = None) -> dict:
    return experiment_model(registry).model_json_schema()
