"""Named physics presets: the method choices every command takes by name.

A preset is a complete choice of the physics (kernel, smoothing length, viscosity, walls, integrator,
density diffusion, terms), written as ``--set`` assignments, with the evidence it stands on.  It enters
an experiment in two ways:

* ``preset: NAME`` in the experiment (default :data:`DEFAULT_PRESET`): the experiment *starts from*
  the preset; the fields the file sets itself win (:func:`apply_preset`).
* ``--method NAME`` on the command line (``run``, ``validate``, ``sweep``, ``converge``, ``stability``,
  ``study``): the preset's physics *whatever the file says*: its assignments go on top of the file, as
  ``--set`` lines would, and ``preset`` is set to NAME.  ``--method label:path=value,...`` is a method of
  one's own: those assignments on top, under the label.
"""
from __future__ import annotations

from dataclasses import dataclass

from sphframe.errors import ExperimentError
from sphframe.experiment.files import TERM_SHORTHANDS, apply_override


@dataclass(frozen=True)
class Preset:
    name: str
    assignments: tuple[str, ...]  #: ``path=value`` lines, applied in order (later ones win)
    summary: str  #: what it is, in a line
    evidence: str  #: where it was measured and what was found (a page of the documentation)


#: the paper's physics (Didier & Neves 2010, SPHysics 2D): every field the other presets change
_PAPER = ("kernel.type=quadratic", "viscosity.type=sps", "boundary.type=repulsive",
          "integrator.type=predictor_corrector", "h_factor=0.92", "density_diffusion=0.0")
_RECOMMENDED = _PAPER + ("kernel.type=wendland_c2", "h_factor=1.1", "boundary.type=dynamic", "density_diffusion=0.1")
_KGC = ("terms+=[{type: kernel_correction}]",)

_ALL = [
    Preset("paper", _PAPER,
           "the paper's configuration: quadratic kernel (h = 0.92 sqrt(2) dx), laminar + SPS, repulsive "
           "walls, predictor-corrector",
           "docs/records/validation.md, 'Wave generation in a flat flume': a regular wave keeps 0.60-0.70 of "
           "its linear height at 1 L (h/10 and h/20), against 0.95-0.97 with `recommended`; for comparison "
           "with the seed"),
    Preset("recommended", _RECOMMENDED,
           "wave propagation: Wendland C2 (h = 1.1 sqrt(2) dx), laminar + SPS, dynamic walls, "
           "delta-SPH 0.1, predictor-corrector",
           "docs/records/validation.md: a regular wave keeps 0.95-0.97 of its linear height at 1 L over the "
           "flat flume; on the 1:20 beach with a wall 0.93 / 0.87 / 0.83 of linear shoaling at 3 / 5 / 7 m "
           "(paper: 0.78 / 0.59 / 0.42; dx 0.025 m); dam-break front 11.4 % RMS (paper 13.1 %) with the "
           "pressure at the hydrostatic scale; Saville mu 0.89 / 0.89 / 0.96 / 0.93 of the paper at dx 0.05 m "
           "with the return pump.  Lighter than the default (2h = 3.1 dx: about half the pairs)"),
    Preset("recommended_h15", _RECOMMENDED + ("h_factor=1.5", "boundary.layers=5"),
           "recommended with a longer smoothing length, h = 1.5 sqrt(2) dx, and 5 layers of wall particles "
           "to cover its support (2h = 4.2 dx)",
           "docs/records/validation.md, 'Beach and wall: the default physics': 1.00 / 0.95 / 0.94 / 0.91 of "
           "linear shoaling at 0.8 / 3 / 5 / 7 m at dx 0.025 m (recommended: 1.00 / 0.93 / 0.87 / 0.83); "
           "dam-break front 10.2 % RMS; a still tank stays in 3 s (with 3 wall layers it leaked).  The "
           "default, since 2026-12-24"),
    Preset("recommended_verlet", _RECOMMENDED + ("integrator.type=verlet", "integrator.cfl=0.2",
                                                 "integrator.corrective_every=40"),
           "recommended with the Verlet integrator (one force evaluation per step, a corrective step every "
           "40 steps, CFL 0.2): half the force evaluations per simulated second",
           "docs/records/validation.md, 'One force evaluation per step: the Verlet integrator': against the "
           "predictor-corrector at CFL 0.2, still tank pressure L2 1.28 % (1.18 %), dam-break front 11.5 % "
           "RMS (11.4 %), flat flume H/H_linear 0.94 at 1 L (0.95, PC at CFL 0.3), Saville configuration 1 "
           "mu 45.4e-3 at dx 0.1 m (46.7e-3 recorded); unstable at CFL 0.25-0.3 with a corrective step every "
           "40 steps (every 20 held at 0.3)"),
    Preset("fast", _RECOMMENDED + ("integrator.type=verlet", "integrator.cfl=0.3", "integrator.corrective_every=20",
                                   "fast_math=true"),
           "recommended with the one-evaluation Verlet integrator at CFL 0.3 (a corrective step every 20 "
           "steps, with which CFL 0.3 held) and the pair loop compiled with fast-math: the cheapest per "
           "simulated second measured",
           "docs/records/performance.md, 'A fast preset': 0.37x the wall time per wave period of case 3.1 "
           "(dx 0.05 m) of the paper's physics in the code of aa990d6; against `recommended`: dam-break front "
           "11.4 % RMS (11.4 %), flat-flume H/H_linear at 1 L 0.938 (0.945), still-tank pressure L2 1.23 % "
           "(1.18 %), Saville configuration 1 mu 45.4e-3 at dx 0.1 m (45.4e-3 the same day), with one density warning "
           "(0.095) there: CFL 0.3 is near the scheme's edge"),
    Preset("recommended_kgc", _RECOMMENDED + _KGC,
           "recommended + the kernel gradient correction of the pressure force",
           "docs/irregular.md: an irregular sea keeps 92-93 % of Hm0 from 0.5 to 1.5 Lp at Hm0/dx = 10 "
           "(87.5-90 % without), for 1.6-1.9x the cost per step"),
    Preset("sphysics", _PAPER + ("boundary.form=sphysics", "boundary.spacing_factor=1.0", "fluid_layout=sphysics"),
           "SPHysics 2D v2.2's own model: the paper's physics with SPHysics' Monaghan wall force, wall "
           "particles dx apart and the fluid dx from the walls",
           "docs/records/validation.md: reproduces SPHysics 2D v2.2 to within 0.025 at every flat-flume gauge"),
    Preset("dbc", _PAPER + ("boundary.type=dynamic",), "the paper's physics with dynamic walls",
           "docs/records/validation.md (the dam break and still water studies)"),
    Preset("dbc_artificial", _PAPER + ("boundary.type=dynamic", "viscosity.type=artificial"),
           "the paper's kernel with dynamic walls and artificial viscosity (DualSPHysics' default walls)",
           "docs/records/validation.md (the dam break and still water studies)"),
    Preset("wendland", _PAPER + ("kernel.type=wendland_c2",), "the paper's physics with the Wendland C2 kernel",
           "docs/records/validation.md (the dam break and still water studies)"),
    Preset("symplectic", _PAPER + ("integrator.type=symplectic",), "the paper's physics, symplectic integrator",
           "docs/records/validation.md (the dam break and still water studies)"),
    Preset("paper_fast", _PAPER + ("fast_math=true",), "the paper's physics, pair loop compiled with fast-math",
           "docs/records/performance.md: about 1.4x on the pair loop; no accuracy change measured on the dam break "
           "and still water"),
    Preset("dbc_artificial_fast", _PAPER + ("boundary.type=dynamic", "viscosity.type=artificial", "fast_math=true"),
           "dbc_artificial compiled with fast-math", "docs/records/performance.md"),
]
PRESETS: dict[str, Preset] = {p.name: p for p in _ALL}

#: the preset an experiment starts from when it names none: the best measured for waves and for
#: free-surface flows alike (docs/records/validation.md, "Beach and wall: the default physics": the
#: only one within 10 % of linear shoaling at every gauge of the beach, the lowest dam-break front error)
DEFAULT_PRESET = "recommended_h15"


def get_preset(name: str, where: str = "preset") -> Preset:
    """The preset called ``name``; an unknown name is one line listing the presets."""
    try:
        return PRESETS[name]
    except (KeyError, TypeError):
        raise ExperimentError(f"{where} {name!r}: unknown preset; choose one of {', '.join(PRESETS)} "
                              f"(`sphframe presets` describes them)") from None


def preset_layer(name: str) -> dict:
    """The experiment fields the preset sets, as data (its assignments applied to an empty experiment)."""
    layer: dict = {}
    for assignment in get_preset(name).assignments:
        apply_override(layer, assignment)
    return layer


def apply_preset(data: dict) -> dict:
    """The experiment ``data`` started from its preset (``data['preset']``, default DEFAULT_PRESET): the
    preset's fields beneath the file's own.  A section the file gives with another ``type:`` replaces the
    preset's section; one without a ``type:`` (or the same) is merged into it; the file's terms follow
    the preset's, replacing a preset term of the same type (and the shorthand that stands for it)."""
    name = data.get("preset", DEFAULT_PRESET)
    layer = preset_layer(name)
    merged = _beneath(layer, data)
    merged["preset"] = name
    return merged


def _beneath(layer: dict, data: dict) -> dict:
    out = dict(layer)
    for key, value in data.items():
        below = out.get(key)
        if isinstance(below, dict) and isinstance(value, dict) and value.get("type", below.get("type")) == below.get("type"):
            out[key] = _beneath(below, value)
        elif key == "terms" and isinstance(below, list) and isinstance(value, list):
            own = {t.get("type") for t in value if isinstance(t, dict)}
            out[key] = [t for t in below if not (isinstance(t, dict) and t.get("type") in own)] + value
        else:
            out[key] = value
    own_terms = {t.get("type") for t in data.get("terms") or [] if isinstance(t, dict)}
    for field, (term_type, _option) in TERM_SHORTHANDS.items():
        if field in layer and field not in data and term_type in own_terms:
            out.pop(field)  # the file gives that term itself, in `terms`
    return out


@dataclass
class Method:
    """A method of a command line: a preset by name, or ``label:path=value,...`` of one's own."""

    name: str
    overrides: list[str]

    @classmethod
    def parse(cls, text: str) -> "Method":
        """``name`` (a preset: its assignments and ``preset=name``) or ``label:path=value,path=value``."""
        name, _, rest = text.partition(":")
        if not rest:
            if name not in PRESETS:
                raise ValueError(f"--method {text!r}: unknown preset; give label:path=value,... or one of "
                                 f"{', '.join(PRESETS)}")
            return cls(name, [*PRESETS[name].assignments, f"preset={name}"])
        return cls(name, [s.strip() for s in rest.split(",") if s.strip()])
