"""The plugin families of sphframe: seven for the physics and the run, one for the metrics of sweeps.

A plugin is a class deriving from one of the abstract interfaces below.  It names itself with
``type_name`` (unique inside its family), carries a pydantic ``Config`` model whose ``type`` field is
``Literal[type_name]`` (so experiments choose it with ``type: <name>``), and contributes numba-compiled
pieces that the engine composes into one specialised loop.  Plugins are *not* called per particle
or per pair from Python: their ``build*`` methods run once, at set-up, and return ``@njit`` functions
whose constants are frozen from the configuration.  docs/plugins.md is the plugin author's guide.

Contracts of the compiled pieces (all arguments float64 unless said; 2D code passes z components = 0):

* Kernel: ``w(r)`` and ``grad_factor(r)`` with ``grad W_ab = grad_factor(r) * r_ab`` (r > 0).
* Viscosity: ``pair(a, b, rx, ry, rz, vx, vy, vz, r2, rho_a, rho_b, c_a, c_b, m_b, gx, gy, gz, tau)``
  returns the acceleration (ax, ay, az) of particle a due to b, where r = r_a - r_b, v = v_a - v_b,
  (gx, gy, gz) = grad_a W_ab and ``tau`` is the (n_stress, N) stress array filled by ``stress``.
  a is a fluid particle; b is a fluid particle or, with walls that are ``fluid_like``, a wall or
  paddle particle (b's velocity is then the wall's: 0, or the paddle's).
  ``stress(grad, rho) -> tuple`` (only when ``needs_velocity_gradient``) turns the velocity gradient
  (dim*dim entries, row-major d v_i / d x_j) into the stress components stored in ``tau``.
* Boundary: ``wall_force(rx, ry, rz, nx, ny, nz, spacing, vx, vy, vz, z_a, p_over_rho_a, c_a, uw, vw, ww)``
  returns the acceleration (ax, ay, az) of a fluid particle a at r_a = r_wall + r (vertical coordinate
  z_a, pressure over density p_a/rho_a, sound speed c_a) from a wall particle with normal n (into the
  fluid), spacing ``spacing`` and velocity (uw, vw, ww) (a paddle's; 0 for fixed walls),
  v = v_a - v_wall; only used when ``fluid_like`` is False.
* Wavemaker: ``kinematics(t, x0, y0, z0) -> (x, y, z, u, v, w, nx, ny, nz)``: position, velocity
  and wall normal at time t of the paddle particle whose rest position is (x0, y0, z0); a paddle with
  run-time state (``feedback_size`` > 0, e.g. active absorption) takes it as a fifth argument.
* Term: pair contributions to named rates of a fluid particle a (``continuity``, ``momentum``,
  ``position``), an optional per-particle ``finish``, an optional pre-pass, and per-particle fields
  it owns; see :class:`Term` and :class:`TermFunctions`.
* Integrator and Probe: plain Python objects that orchestrate compiled calls; see their docstrings.
* Metric: a plain Python function of a finished run file (no compiled piece): ``compute(run)``
  returns one number for the results table of a sweep (see :class:`Metric`).
"""
from __future__ import annotations

import abc
from collections import namedtuple
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable, ClassVar

import numpy as np
from pydantic import ConfigDict, Field

from sphframe.limits import StrictModel

if TYPE_CHECKING:  # pragma: no cover
    from sphframe.core.context import BuildContext
    from sphframe.experiment.geometry import SceneGeometry
    from sphframe.run.model import Model
    from sphframe.run.simulation import Simulation


class PluginConfig(StrictModel):
    """Base of every plugin's configuration model.  Subclasses add ``type: Literal[...]``.

    As every configuration model (sphframe.limits.StrictModel), it refuses unknown fields, NaN and
    +-inf in float fields, booleans given for numbers and lists longer than 10,000 items."""

    model_config = ConfigDict(frozen=True)


class Plugin(abc.ABC):
    """Common base: a family name, a type name and a validated config."""

    family: ClassVar[str] = ""
    type_name: ClassVar[str] = ""
    Config: ClassVar[type[PluginConfig]] = PluginConfig

    def __init__(self, config: PluginConfig | None = None):
        if config is None:
            config = self.Config(type=self.type_name)
        self.config = config

    @classmethod
    def describe(cls) -> str:
        """The first paragraph of the class docstring, on one line."""
        para = (cls.__doc__ or "").strip().split("\n\n")[0]
        return " ".join(line.strip() for line in para.splitlines())


# --------------------------------------------------------------------------------------------------
class Kernel(Plugin):
    """Smoothing kernel W(r, h) = sigma_d / h^d * f(q), q = r/h, compact support ``support * h``."""

    family = "kernel"
    support: ClassVar[float] = 2.0

    @abc.abstractmethod
    def sigma(self, dim: int) -> float:
        """Normalisation constant sigma_d so that the kernel integrates to one in ``dim`` dimensions."""

    @abc.abstractmethod
    def shape_functions(self):
        """Return two ``@njit`` functions ``(f(q), df_dq(q))`` of the dimensionless shape."""

    def build(self, dim: int, h: float):
        """Compile ``(w(r), grad_factor(r))`` with h, sigma and the support frozen in."""
        from numba import njit

        f, df = self.shape_functions()
        norm = self.sigma(dim) / h**dim
        inv_h = 1.0 / h
        qmax = float(self.support)

        @njit(inline="always")
        def w(r):
            q = r * inv_h
            if q >= qmax:
                return 0.0
            return norm * f(q)

        @njit(inline="always")
        def grad_factor(r):
            q = r * inv_h
            if q >= qmax or r <= 0.0:
                return 0.0
            return norm * inv_h * df(q) / r

        return w, grad_factor


# --------------------------------------------------------------------------------------------------
class Viscosity(Plugin):
    """Dissipative term of the momentum equation."""

    family = "viscosity"
    needs_velocity_gradient: ClassVar[bool] = False

    def n_stress(self, dim: int) -> int:
        """Number of stress components stored per particle (0 if no per-particle stress)."""
        return dim * (dim + 1) // 2 if self.needs_velocity_gradient else 0

    @abc.abstractmethod
    def build(self, ctx: "BuildContext"):
        """Return the compiled ``pair`` function (see the module docstring)."""

    def build_stress(self, ctx: "BuildContext"):
        """Return the compiled ``stress(grad, rho)`` function; only for velocity-gradient models."""
        raise NotImplementedError

    def viscous_dt(self, ctx: "BuildContext") -> float:
        """An extra time-step limit (s) from this model, or ``inf``."""
        return float("inf")


# --------------------------------------------------------------------------------------------------
class Boundary(Plugin):
    """Solid walls: how they are discretised into particles and how they act on the fluid."""

    family = "boundary"
    #: wall particles behave as fluid particles held in place (density evolves, pressure acts).
    fluid_like: ClassVar[bool] = False

    @abc.abstractmethod
    def discretise(self, points: np.ndarray, dx: float, closed: bool = False):
        """Place wall particles along the polyline ``points`` (n, dim) (fluid on the left of each
        segment, walking from one point to the next).

        Returns ``(positions (m, dim), normals (m, dim), spacing (m,), depth (m,))`` where the normals
        point into the fluid and ``depth`` (m) is the crossing threshold: a fluid particle whose offset
        from a wall particle along its normal is below ``depth`` has crossed the wall.  The built-in
        plugins use (distance of the particle behind the wall line) - dx/2, so a graze of less than
        half a spacing is tolerated; ``-inf`` means never, for particles at convex corners whose
        mean normal does not bound the solid.
        """

    @property
    def wall_viscosity(self) -> float:
        """Factor (-) on the viscous force that ``fluid_like`` wall particles exert on the fluid: 1 as
        between fluid particles, 0 none (free slip); from the config's ``viscosity_factor`` where it
        has one.  The engine compiles it in (1 leaves the loop as it was)."""
        return float(getattr(self.config, "viscosity_factor", 1.0))

    def particles_per_length(self, dx: float) -> float:
        """Wall particles per metre of polyline (1/m) at particle spacing ``dx`` (m), for the size
        estimate made before any particle is built: ``layers / (spacing_factor dx)`` from the config
        (1 layer and factor 1 where it has neither); override it if a plugin discretises otherwise."""
        layers = getattr(self.config, "layers", 1)
        factor = getattr(self.config, "spacing_factor", 1.0)
        return layers / (factor * dx)

    def build(self, ctx: "BuildContext"):
        """Return the compiled ``wall_force`` (only needed when ``fluid_like`` is False)."""
        from numba import njit

        @njit(inline="always")
        def wall_force(rx, ry, rz, nx, ny, nz, spacing, vx, vy, vz, z_a, p_over_rho, c_a, uw, vw, ww):
            return 0.0, 0.0, 0.0

        return wall_force


# --------------------------------------------------------------------------------------------------
class Wavemaker(Plugin):
    """A moving paddle made of boundary particles with prescribed kinematics."""

    family = "wavemaker"

    @abc.abstractmethod
    def rest_polyline(self, ctx: "BuildContext") -> np.ndarray:
        """The paddle's face at rest, as a polyline (n, dim) with the fluid on its left."""

    @abc.abstractmethod
    def build(self, ctx: "BuildContext"):
        """Return the compiled ``kinematics(t, x0, y0, z0)`` function (see the module docstring)."""

    def summary(self, ctx: "BuildContext") -> dict[str, Any]:
        """Derived quantities (stroke, wave number, ...) written to the output file's metadata."""
        return {}

    # ---- optional feedback from the run into the kinematics (active absorption) ------------------
    def feedback_size(self, ctx: "BuildContext") -> int:
        """The number of floats of run-time state the compiled kinematics read (default 0: none).

        With n > 0, ``build`` returns ``kinematics(t, x0, y0, z0, state)``, ``state`` a float64 array of
        n entries that :meth:`feedback` updates in place once per step from Python (the paddle mover
        passes it; numba would freeze an array captured by the closure instead).  The state is saved
        in checkpoints."""
        return 0

    def feedback_setup(self, sim: "Model", state: np.ndarray) -> None:
        """Called once with the particles at rest (t = 0), before the first step and before a resumed
        run's checkpoint is loaded (which then overwrites ``state``)."""

    def feedback(self, sim: "Model", state: np.ndarray) -> None:
        """Update ``state`` from the run at a step boundary (time ``sim.time``), before the integrator's
        step moves the paddle through it.  Per step, not per particle: heavy work in compiled calls."""


# --------------------------------------------------------------------------------------------------
class Integrator(Plugin):
    """Advances the state by one (variable) time step.

    ``setup(sim)`` allocates the buffers it needs once; ``step(sim) -> dt`` advances ``sim.state`` by
    one step from ``sim.time`` and returns the step used; ``sim`` is the
    :class:`~sphframe.run.model.Model` (what the step changes).  It calls the compiled pieces the
    model offers: ``sim.compute_rates()`` (fills ``sim.rates``: ``acc``, ``drho``, and ``xsph``,
    the sum of the ``position`` terms, to be added to the advection velocity when
    ``sim.use_xsph``), ``sim.move_paddles(t)`` and its own update kernels.
    """

    family = "integrator"
    evaluations_per_step: ClassVar[int] = 2

    @abc.abstractmethod
    def setup(self, sim: "Model") -> None: ...

    @abc.abstractmethod
    def step(self, sim: "Model") -> float: ...


# --------------------------------------------------------------------------------------------------
class ProbeConfig(PluginConfig):
    """Base of a probe's configuration: the name of its time series and its sampling interval."""

    name: str | None = Field(None, description="name of the time series in the output (default: the type)")
    interval: float = Field(0.01, gt=0.0, description="sampling interval (s); at least 1e-6 s "
                            "and at most 1e7 samples over time.end")

    def check_placement(self, scene: "SceneGeometry") -> "ProbeConfig | None":
        """Check where the probe stands against the experiment's scene, when the experiment is
        validated (``sphframe validate``, the start of ``sphframe run``): raise ``ValueError`` with
        one line saying what is misplaced and the fix (the experiment prefixes ``probes.K (type
        ...)``).  Return None, or a copy of this config with fields the scene determines (e.g.
        ``self.model_copy(update={"x": ...})``).  ``scene`` is a
        :class:`sphframe.experiment.geometry.SceneGeometry`: wall polylines, paddles, the water at
        rest, the still-water level and the flumes' labelled segments.  Default: no check."""
        return None


class Probe(Plugin):
    """Samples the state every ``interval`` seconds of simulated time and stores time series.

    ``columns`` names the recorded quantities; ``sample(sim)`` returns one row (a sequence of floats
    of the same length); ``setup(sim)`` runs once before the first sample.  ``sim`` is the
    :class:`~sphframe.Simulation` (it forwards the model's attributes: ``sim.state``, ``sim.time``,
    ...).  Subclass it in user code and pass an instance to :class:`sphframe.Simulation`
    (``probes=[...]``) to record anything.
    """

    family = "probe"

    def __init__(self, config: PluginConfig | None = None):
        super().__init__(config)
        self.name = getattr(self.config, "name", None) or self.type_name
        self.interval = float(getattr(self.config, "interval", 0.01))

    def columns(self) -> list[str]:
        return ["value"]

    def setup(self, sim: "Simulation") -> None:
        """Called once, after the particles exist and before the first sample."""

    @abc.abstractmethod
    def sample(self, sim: "Simulation"): ...

    def relocated(self, sim: "Simulation", index) -> None:
        """The particles at memory indices ``index`` were moved by the scene, not by the flow (a
        flume's return pump): a probe that follows particles resets their state here."""

    def units(self) -> list[str]:
        return [""] * len(self.columns())


# --------------------------------------------------------------------------------------------------
class MetricUnavailable(Exception):
    """A metric cannot be computed for this run; the message says why (the sweep records NaN and it)."""


class MetricConfig(PluginConfig):
    """Base of every metric's configuration: its column name and an optional reference value."""

    name: str | None = Field(None, description="column name in the results table; default the type")
    relative_to: float | None = Field(None, description="report |value / relative_to - 1| instead of "
                                      "the value (-); in the metric's own unit")


class Metric(Plugin):
    """A named number computed from a finished run file: a column of a sweep's results table.

    ``compute(run)`` receives a :class:`sphframe.analysis.run.RunFile` (root attributes, the stored
    experiment, probes, lost table, ``path`` for anything else, ``memo`` to share work between
    metrics of the same file) and returns a float; it raises :class:`MetricUnavailable` with a
    reason when the run does not allow it (the sweep then records NaN and the reason).  ``unit``
    names the unit of the value.
    """

    family = "metric"
    unit: ClassVar[str] = "-"
    Config: ClassVar[type[MetricConfig]] = MetricConfig

    @property
    def name(self) -> str:
        return self.config.name or self.type_name

    @abc.abstractmethod
    def compute(self, run) -> float: ...

    def evaluate(self, run) -> float:
        """``compute`` then, with ``relative_to``, the relative deviation from it."""
        value = float(self.compute(run))
        ref = self.config.relative_to
        return abs(value / ref - 1.0) if ref is not None else value


# --------------------------------------------------------------------------------------------------
RATES = ("continuity", "momentum", "position")  #: the rates a term may contribute to

PairArrays = namedtuple("PairArrays", "pos vel rho mass kind vol press csound")
PairArrays.__doc__ = """The particle arrays a term's compiled pieces receive as ``P`` (current state,
index [d, i] for vectors, [i] for scalars): ``pos``, ``vel`` (dim, N; m, m/s), ``rho`` (kg/m^3),
``mass`` (kg, kg/m in 2D), ``kind`` (int8: 0 fluid, 1 wall, 2 paddle), ``vol`` = mass/rho,
``press`` (Pa) and ``csound`` (m/s) of this evaluation."""


@dataclass(frozen=True)
class FieldSpec:
    """A per-particle field a term owns: ``components`` float64 rows of ``fields`` (the array its
    compiled pieces receive), set to ``initial`` when the particles are built, permuted with the
    particles when memory is re-sorted and, with ``save``, written to every snapshot under ``name``
    (an (N,) dataset for one component, (components, N) otherwise)."""

    name: str
    components: int = 1
    initial: float = 0.0
    save: bool = True


@dataclass(frozen=True)
class PrePass:
    """A pass over the pairs before the main one, whose per-particle result (stored in the term's
    own fields) the term's pair functions can read for either particle of a pair.

    ``init``: the accumulator's initial value, a flat tuple of floats; ``pair(acc, i, j, rx, ry, rz,
    r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields) -> acc`` (the same pairs as the term's, see
    :class:`Term`); ``store(i, acc, P, fields)`` writes particle i's result into column i of
    ``fields`` (returns nothing)."""

    init: tuple
    pair: Callable
    store: Callable


@dataclass(frozen=True)
class TermFunctions:
    """What ``Term.build`` returns: ``@njit(inline="always")`` functions, constants frozen in.

    Pair functions, called for fluid particle i and each neighbour j the term acts on within the
    kernel support, with r = r_i - r_j (rx, ry, rz; r2 = |r|^2, r = |r| > 0), v = v_i - v_j (vx, vy,
    vz), ``F`` = grad_factor(r) so that grad_i W_ij = F (rx, ry, rz), the densities rho_i, rho_j
    (kg/m^3) and j's mass m_j, ``P`` the :class:`PairArrays` and ``fields`` the (rows, N) array of
    term-owned fields::

        continuity(i, j, rx, ry, rz, r2, r, F, vx, vy, vz, rho_i, rho_j, m_j, P, fields) -> float
        momentum(  ... the same ...) -> (ax, ay, az)
        position(  ... the same ...) -> (ux, uy, uz)

    in kg/m^3/s (drho_i/dt), m/s^2 (dv_i/dt) and m/s (a velocity added to the advection velocity).
    Each is summed over the pairs into the particle's rate (2D: return 0.0 for z; return flat tuples
    of floats).  Without a ``finish``, a term's contributions go straight into the particle's
    running sums, right after the pair's built-in continuity term.
    With ``finish(i, drho, ax, ay, az, ux, uy, uz, P, fields) -> (drho, ax, ay, az, ux, uy, uz)``
    the term's own sums over the pairs (0 for a rate it has no pair function for) are handed to it
    once per fluid particle and what it returns for the rates the term declares is added to the
    particle's rates (after gravity, for momentum); a term may contribute through ``finish`` alone
    (a body force).  ``prepass``: see :class:`PrePass`."""

    continuity: Callable | None = None
    momentum: Callable | None = None
    position: Callable | None = None
    finish: Callable | None = None
    prepass: PrePass | None = None


@dataclass(frozen=True)
class TermEnv:
    """What the engine hands to ``Term.build`` besides the BuildContext: the compiled kernel
    (``w(r)`` in 1/m^dim and ``grad_factor(r)`` in 1/m^(dim+2), h frozen in) and ``rows``, the first
    row in ``fields`` of each field the term owns (by FieldSpec name)."""

    w: Callable
    grad_factor: Callable
    rows: dict


class Term(Plugin):
    """A term of the equations: compiled pair contributions to the rates of fluid particles.

    ``rates`` names the rates it contributes to (a subset of ``continuity``, ``momentum``,
    ``position``; ``position`` is a correction of the advection velocity, as XSPH's, and the sum of
    all position terms is ``sim.rates.xsph``).  ``pairs`` says which neighbours j it acts on:
    ``"fluid"`` (fluid j only) or ``"all"`` (fluid, wall and paddle j; for non-fluid-like walls the
    kernel quantities are computed for those pairs only when some term asks).  Both may be
    properties depending on the config.  ``fields(dim)`` lists the per-particle fields it owns;
    ``build(ctx, env)`` returns its :class:`TermFunctions`.  The engine folds the chosen terms'
    functions into the one compiled pair loop (in the order of the experiment's ``terms`` list,
    after the ones ``density_diffusion`` and ``xsph_epsilon`` imply); with no term, nothing of this
    is compiled in.
    """

    family = "term"
    rates: ClassVar[tuple[str, ...]] = ()
    pairs: ClassVar[str] = "fluid"

    def fields(self, dim: int) -> tuple[FieldSpec, ...]:
        return ()

    @abc.abstractmethod
    def build(self, ctx: "BuildContext", env: TermEnv) -> TermFunctions: ...


FAMILIES: dict[str, type[Plugin]] = {
    "kernel": Kernel,
    "viscosity": Viscosity,
    "boundary": Boundary,
    "wavemaker": Wavemaker,
    "integrator": Integrator,
    "probe": Probe,
    "term": Term,
    "metric": Metric,
}
