"""The documentation site: it builds strictly, the tutorial's commands run, no page speaks of internal work.

- the MkDocs site (mkdocs.yml, docs/) builds with ``--strict``: a warning (a broken internal link or
  anchor, a page missing from the nav, a docstring mkdocstrings cannot read) fails the build;
- every shell command of the tutorial (the ``sh`` fenced blocks of docs/tutorial.md) runs, in the order
  written, in a copy of examples/, with ``sphframe run`` made test size by appended ``--set`` options;
  the files the page names under examples/ exist afterwards;
- no page and no README line refers to internal work periods or issue numbers.

The helpers are shared with tests/test_readme.py.
"""
from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: ``--set`` options appended to ``sphframe run EXPERIMENT ...`` to make a documented run test size
#: (a later --set of the same field wins over the one written in the page)
#: (a later --set of the same field wins over the one written in the page).  The particle sizes are those
#: of other tests (tests/test_run_and_output.py, tests/test_flume.py), so that their compiled loops are shared.
TEST_SIZE = {
    "dam_break_2d.yaml": ["--set", "dx=0.0073", "--set", "time.end=0.05"],
    "saville_1to3.yaml": ["--set", "dx=0.1", "--set", "time.max_steps=200"],
    "dike_1to3_jonswap.yaml": ["--set", "dx=0.04", "--set", "time.max_steps=100"],
}
#: the one-line refusals a command gives a test-size record, which holds no whole wave: the analysis of
#: overtopping refuses statistics it cannot know (tests/test_run_analysis.py checks them on full records)
TOO_SHORT = (("analyse", "run longer"),)
#: set-up steps a test cannot repeat (the suite itself; installing into the test's environment)
SKIPPED = (["python", "-m", "pip", "install"], ["python", "-m", "pytest"])


def shell_commands(markdown: str, languages=("sh",)) -> list[str]:
    """The commands of the fenced code blocks of the given languages, in order: one per line, a
    trailing backslash continuing it, ``&&`` splitting it, comments removed."""
    commands = []
    for block in re.findall(r"^```(\w+)[^\n]*\n(.*?)^```", markdown, flags=re.S | re.M):
        lang, body = block
        if lang not in languages:
            continue
        body = re.sub(r"\s*\\\n\s*", " ", body)
        for line in body.splitlines():
            line = line.strip()
            if not line or line.startswith("#"):
                continue
            for part in line.split("&&"):
                if part.strip():
                    commands.append(part.strip())
    return commands


def to_test_size(argv: list[str]) -> list[str]:
    """``sphframe run EXP ...`` with the test-size options of EXP appended; other commands unchanged."""
    if argv[:2] == ["sphframe", "run"]:
        exp = Path(argv[2]).name
        assert exp in TEST_SIZE, f"no test size known for {exp}: add it to TEST_SIZE in tests/test_docs.py"
        return argv + TEST_SIZE[exp]
    return argv


def run_commands(commands: list[str], workdir: Path, timeout: float = 600) -> list[list[str]]:
    """Run documented commands in ``workdir`` (which holds a copy of examples/), failing on the first that
    fails.  ``sphframe`` is this environment's (``python -m sphframe.cli``).  Returns what was run."""
    env = dict(os.environ, MPLBACKEND="Agg", NUMBA_NUM_THREADS="1", COLUMNS="100")
    ran = []
    for command in commands:
        argv = shlex.split(command, comments=True)
        if not argv or any(argv[:len(s)] == s for s in SKIPPED):
            continue
        assert argv[0] == "sphframe", f"a documented command the test cannot run: {command}"
        argv = to_test_size(argv)
        proc = subprocess.run([sys.executable, "-m", "sphframe.cli"] + argv[1:], cwd=workdir, env=env,
                              capture_output=True, text=True, timeout=timeout)
        refused = proc.returncode == 2 and any(argv[1] == cmd and why in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
                                               for cmd, why in TOO_SHORT)
        assert proc.returncode == 0 or refused, (f"`{command}` failed (run as {argv}), exit {proc.returncode}:\n"
                                                 f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
        assert "Traceback" not in proc.stderr, f"`{command}` printed a traceback:\n{proc.stderr[-3000:]}"
        ran.append(argv)
    return ran


def named_outputs(markdown: str) -> list[str]:
    """Paths of run outputs (.h5, .xdmf, .png) under examples/ that a page names."""
    return sorted(set(re.findall(r"examples/[\w./-]+?\.(?:h5|xdmf|png)\b", markdown)))


def copy_examples(tmp_path: Path) -> Path:
    shutil.copytree(ROOT / "examples", tmp_path / "examples",
                    ignore=shutil.ignore_patterns("*.h5", "*.xdmf", "*_frames", "__pycache__"))
    return tmp_path


# --------------------------------------------------------------------------------- the helpers
def test_shell_commands_are_extracted_as_written():
    page = ("text\n```sh\nsphframe run a.yaml --set dx=1 \\\n    --set b=2   # comment\n\n# only a comment\n"
            "python -m pip install -e . && sphframe run b.yaml\n```\n"
            "```text\nparaview x.xdmf\n```\n```yaml\nname: x\n```\n")
    assert shell_commands(page) == ["sphframe run a.yaml --set dx=1 --set b=2   # comment",
                                    "python -m pip install -e .", "sphframe run b.yaml"]
    assert to_test_size(shlex.split("sphframe run examples/saville_1to3.yaml --set dx=0.1", comments=True)) == [
        "sphframe", "run", "examples/saville_1to3.yaml", "--set", "dx=0.1"] + TEST_SIZE["saville_1to3.yaml"]
    with pytest.raises(AssertionError, match="no test size known"):
        to_test_size(["sphframe", "run", "examples/unknown.yaml"])
    assert documented_runs("    NUMBA_NUM_THREADS=2 sphframe run a.yaml --set dx=1 \\\n        -o b.h5\n"
                           "    sphframe run EXP [--set ...] --resume\ntext sphframe run c.yaml\n") == [
        "a.yaml --set dx=1 -o b.h5"]


def test_a_failing_command_fails_the_test(tmp_path):
    with pytest.raises(AssertionError, match="failed"):
        run_commands(["sphframe validate examples/does_not_exist.yaml"], copy_examples(tmp_path))


# ------------------------------------------------------------------------------------- the site
def test_site_builds_strictly(tmp_path):
    site = tmp_path / "site"
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")
    # (not --quiet: it hides the warnings from the counter that --strict fails on)
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f",
                           str(ROOT / "mkdocs.yml"), "-d", str(site)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-5000:] + proc.stderr[-5000:]
    assert "WARNING" not in proc.stderr, proc.stderr[-5000:]
    # the reference pages are generated from the code: each names what it documents
    cli = (site / "reference" / "cli" / "index.html").read_text()
    for command in ("run", "validate", "plugins", "schema", "analyse", "render", "study", "sweep",
                    "converge", "stability"):
        assert f"sphframe {command}" in cli
    assert "--resume" in cli
    schema = (site / "reference" / "schema" / "index.html").read_text()
    for model in ("Flume", "Tank", "FluidBlock", "SlopeSegment", "ArcSegment", "PistonConfig",
                  "IrregularPistonConfig", "GaugeConfig", "OvertoppingConfig", "WallForceConfig", "Pump"):
        assert f'id="{model.lower()}"' in schema, model
    assert "still_water_level" in schema and "(m)" in schema
    plugins = (site / "reference" / "plugins" / "index.html").read_text()
    for name in ("wendland_c2", "sps", "dynamic", "predictor_corrector", "piston", "overtopping",
                 "kernel_correction", "front_rms"):
        assert name in plugins, name
    assert "lucy" not in plugins  # the test suite's demo plugin is not sphframe's
    api = (site / "reference" / "api" / "index.html").read_text()
    for name in ("run_experiment", "Simulation", "load_experiment", "make_experiment", "get_registry"):
        assert name in api, name
    # the generated pages (help texts, docstrings, field descriptions) speak of runs and dates too
    for page in (cli, schema, plugins, api):
        text = re.sub(r"<[^>]+>", " ", page)
        assert not internal_references(text), internal_references(text)[:5]


def test_a_broken_link_fails_the_build(tmp_path):
    """The site's settings (strict, link and anchor validation) on a one-page site with a broken link and
    a broken anchor: the build fails and names both."""
    import yaml

    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text())
    for key in ("hooks", "plugins", "nav", "exclude_docs"):
        config.pop(key, None)
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "index.md").write_text("# Home\n\n[gone](moved.md) and [here](#no-such-heading)\n")
    config.update(docs_dir=str(docs), site_dir=str(tmp_path / "site"))
    (tmp_path / "mkdocs.yml").write_text(yaml.safe_dump(config))
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(tmp_path / "mkdocs.yml")],
                          cwd=tmp_path, env=dict(os.environ, NO_MKDOCS_2_WARNING="1"), capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode != 0
    assert "moved.md" in proc.stderr and "no-such-heading" in proc.stderr, proc.stderr[-3000:]


# --------------------------------------------------------------------------------- the tutorial
def test_every_tutorial_command_runs(tmp_path):
    page = (ROOT / "docs" / "tutorial.md").read_text()
    commands = shell_commands(page)
    assert len(commands) >= 8
    work = copy_examples(tmp_path)
    ran = run_commands(commands, work)
    assert [a[:2] for a in ran].count(["sphframe", "run"]) == 2
    for path in named_outputs(page):
        assert (work / path).exists(), f"docs/tutorial.md names {path}, which its commands did not write"
    assert list((work / "examples" / "dam_break_2d_frames").glob("*.png"))
    assert list((work / "examples" / "saville_1to3_frames").glob("*velocity*.png")) or \
        len(list((work / "examples" / "saville_1to3_frames").glob("*.png"))) > 1


# ------------------------------------------------------- every documented run is a valid experiment
RUN_LINE = re.compile(r"^\s*(?:[A-Z_]+=\S+\s+)*sphframe run\s+(.*)$")


def documented_runs(text: str) -> list[str]:
    """The arguments of every ``sphframe run`` command line of a page (code blocks, indented or fenced,
    continuation lines joined), leaving out synopses with placeholders (``EXP``, ``...``, ``[...]``)."""
    text = re.sub(r"\s*\\\n\s*", " ", text)
    found = []
    for line in text.splitlines():
        m = RUN_LINE.match(line)
        if m and not re.search(r"\bEXP\b|\.\.\.|\[", m.group(1)):
            found.append(m.group(1))
    return found


def test_every_documented_run_validates():
    """Each `sphframe run` a page or the README shows names an experiment of the repository and --set
    options it accepts (checked as `sphframe validate` does, without running)."""
    from sphframe import ExperimentError, load_experiment

    pages = [ROOT / "README.md"] + sorted((ROOT / "docs").rglob("*.md"))
    checked, bad = 0, []
    for page in pages:
        for args in documented_runs(page.read_text()):
            argv = shlex.split(args, comments=True)
            exp, sets = argv[0], [argv[i + 1] for i, a in enumerate(argv) if a == "--set"]
            try:
                load_experiment(ROOT / exp, sets)
            except (ExperimentError, OSError) as exc:
                bad.append(f"{page.relative_to(ROOT)}: sphframe run {args}: {exc}")
            checked += 1
    assert checked >= 10
    assert not bad, "\n".join(bad)


# ------------------------------------------------------------------ no internal work in the text
INTERNAL = re.compile(r"\bsessions?\s+\d|\bthis session\b|\bissues?\s+#?\d+|(?<![\w&])#\d+\b", re.I)


def internal_references(text: str) -> list[str]:
    return [line.strip() for line in text.splitlines() if INTERNAL.search(line)]


def test_internal_reference_pattern():
    for bad in ("session 17", "sessions 14 and 16", "Session 5's attempt", "this session's code",
                "issue 11", "issue #4", "see #12", "(#3)"):
        assert internal_references(bad), bad
    for fine in ("run of 2026-12-22", "the sessions of a cluster", "## Heading", "colour #fff",
                 "configuration 3", "&#8212;"):
        assert not internal_references(fine), fine


def test_no_page_refers_to_internal_work():
    pages = [ROOT / "README.md"] + sorted((ROOT / "docs").rglob("*.md"))
    found = {str(p.relative_to(ROOT)): internal_references(p.read_text()) for p in pages}
    found = {k: v for k, v in found.items() if v}
    assert not found, found
