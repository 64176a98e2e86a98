"""The published value an experiment names beside a measurement (e.g. the paper's mu of a Saville
configuration on the overtopping section): part of the experiment's data, left out of a run's identity."""
from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field, model_validator


class OvertoppingReference(BaseModel):
    """The published overtopping of the configuration an overtopping section measures, e.g. the
    paper's mu for that configuration: ``sphframe analyse`` prints it beside the run's mu, with
    the ratio, and marks it in the ``--plot`` figures."""

    model_config = ConfigDict(extra="forbid")

    mu: float = Field(gt=0.0, description="reference dimensionless mean overtopping mu = Q / (H sqrt(g H)) (-)")
    sigma: float | None = Field(None, ge=0.0, description="reference standard deviation of the per-wave mu_i (-)")
    waves: tuple[int, int] | None = Field(None, description="first and last wave (1-based, inclusive) of the "
                                          "reference statistics, e.g. [2, 6]; analyse says when its own differ")
    source: str = Field(min_length=1, description="where the value comes from: paper, table, configuration")

    @model_validator(mode="after")
    def _waves_ordered(self):
        if self.waves is not None and not 1 <= self.waves[0] <= self.waves[1]:
            raise ValueError(f"waves must be [n1, n2] with 1 <= n1 <= n2, got {list(self.waves)}")
        return self


def without_references(experiment: dict) -> dict:
    """The experiment (a JSON dict, changed in place and returned) without its probes' ``reference``
    entries: a published value to compare with changes what ``sphframe analyse`` prints, not what a
    run computes, so the identity of a run (a sweep's cache key, a resume's check) leaves it out.  Nor
    does an overtopping section's ``at`` once its ``x`` is resolved: ``at: crest`` and ``x: 28.5`` on
    that crest are the same run."""
    for probe in experiment.get("probes") or []:
        if isinstance(probe, dict):
            probe.pop("reference", None)
            if probe.get("x") is not None:  # the section's x, resolved from the segment `at` names, is the run's
                probe.pop("at", None)
    return experiment
