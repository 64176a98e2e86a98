"""Stability maps on the sweep engine: the envelope rule, and a two-point map of a dam break whose
CFL = 1 run blows up."""
import csv

from conftest import ROOT
from sphframe.studies.stability import envelope


def test_envelope_is_the_largest_acceptable_value_of_the_first_axis():
    rows = [dict(method="a", cfl=0.2, c=10, outcome="stable"), dict(method="a", cfl=0.4, c=10, outcome="noisy"),
            dict(method="a", cfl=0.8, c=10, outcome="blew_up"), dict(method="a", cfl=0.2, c=20, outcome="clumped"),
            dict(method="b", cfl=0.2, c=10, outcome="stable"), dict(method="b", cfl=0.8, c=10, outcome="stable")]
    env = {(e["method"], e["c"]): e for e in envelope(rows, ["cfl", "c"], {"stable"})}
    assert env[("a", 10)]["largest_acceptable_cfl"] == 0.2 and env[("a", 10)]["failures"] == "blew_up noisy"
    assert env[("a", 20)]["largest_acceptable_cfl"] is None
    assert env[("b", 10)]["largest_acceptable_cfl"] == 0.8
    env = {(e["method"], e["c"]): e for e in envelope(rows, ["cfl", "c"], {"stable", "noisy"})}
    assert env[("a", 10)]["largest_acceptable_cfl"] == 0.4


def test_a_two_point_map_finds_the_blow_up(tmp_path, capsys):
    from sphframe.cli import main

    args = ["stability", str(ROOT / "examples" / "dam_break_2d.yaml"), "--set", "dx=0.0146", "--set", "time.end=0.06",
            "--set", "time.output_interval=0.03", "--axis", "integrator.cfl=0.2,1.0", "--method", "paper",
            "--accept", "stable,noisy,clumped", "--workers", "1", "--out", str(tmp_path)]
    assert main(args) == 0
    printed = capsys.readouterr().out
    with open(tmp_path / "stability.csv") as f:
        rows = {r["integrator.cfl"]: r for r in csv.DictReader(f)}
    assert rows["1.0"]["outcome"] == "blew_up" and float(rows["1.0"]["t_blew_up"]) > 0.0
    assert "outside the band" in rows["1.0"]["detail"]
    assert rows["0.2"]["outcome"] in ("stable", "noisy", "clumped")
    assert "largest stable/noisy/clumped integrator.cfl = 0.2" in printed
    assert (tmp_path / "stability_paper.png").stat().st_size > 10_000
    # classified again from the files, nothing run: a clump threshold of 0.01 dx leaves the CFL 0.2 run unclumped
    before = (tmp_path / "results.csv").read_text()
    assert main(["stability", "unused.yaml", "--out", str(tmp_path), "--restate", "--clump", "0.01"]) == 0
    assert (tmp_path / "results.csv").read_text() == before
    with open(tmp_path / "stability.csv") as f:
        again = {r["integrator.cfl"]: r for r in csv.DictReader(f)}
    assert again["1.0"]["outcome"] == "blew_up" and "clumped" not in again["0.2"]["detail"]
    assert float(again["0.2"]["paired_fraction"]) == 0.0
    assert main(["stability", "unused.yaml", "--out", str(tmp_path), "--restate", "--paired", "1.5"]) == 2
