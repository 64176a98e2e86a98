"""Named physics presets: the method choices every command takes by name (``run``, ``validate``,
``sweep``, ``converge``, ``stability``, ``study``: ``--method NAME`` or ``--method name:path=value,...``).

A preset is a list of assignments in the ``--set`` syntax, applied on top of an experiment.  Each one
names the evidence it stands on (a page of the documentation and what was measured there).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Method:
    name: str
    overrides: list[str]

    @classmethod
    def parse(cls, text: str) -> "Method":
        """``name`` or ``name:path=value,path=value`` (a preset name alone: see PRESETS)."""
        name, _, rest = text.partition(":")
        if not rest:
            if name not in PRESETS:
                raise ValueError(f"--method {text!r}: unknown preset; give name:path=value,... or one of "
                                 f"{sorted(PRESETS)}")
            return cls(name, list(PRESETS[name]))
        return cls(name, [s.strip() for s in rest.split(",") if s.strip()])


PRESETS = {
    "paper": [],  # quadratic, laminar + SPS, repulsive walls, predictor-corrector
    "dbc": ["boundary.type=dynamic"],
    "dbc_artificial": ["boundary.type=dynamic", "viscosity.type=artificial"],
    "wendland": ["kernel.type=wendland_c2"],
    "symplectic": ["integrator.type=symplectic"],
    "paper_fast": ["fast_math=true"],  # the paper's, pair loop compiled with fast-math
    "dbc_artificial_fast": ["boundary.type=dynamic", "viscosity.type=artificial", "fast_math=true"],
    # SPHysics 2D v2.2's own model: its Monaghan wall force, wall particles dx apart, fluid dx from the walls
    "sphysics": ["boundary.form=sphysics", "boundary.spacing_factor=1.0", "fluid_layout=sphysics"],
    # the wave-propagation settings of docs/validation.md
    "recommended": ["kernel.type=wendland_c2", "h_factor=1.1", "boundary.type=dynamic", "density_diffusion=0.1"],
}
# ... with the kernel gradient correction of the pressure force: irregular seas lose 7-8 % instead of
# 10-12.5 % by 1.5 Lp at Hm0/dx = 10, for 1.6-1.9x the cost per step (docs/irregular.md, docs/validation.md)
PRESETS["recommended_kgc"] = PRESETS["recommended"] + ["terms+=[{type: kernel_correction}]"]


