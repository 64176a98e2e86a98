"""README.md: short, its two set-up commands first and as .ci/run runs them, and every command it shows runs
as written (paths included), at test size (tests/test_docs.py's helpers: the ``sh`` blocks are extracted,
``sphframe run`` gets test-size ``--set`` options appended, and the pip and pytest steps are skipped)."""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the helpers, whatever pytest's import mode
from test_docs import ROOT, copy_examples, named_outputs, run_commands, shell_commands

README = ROOT / "README.md"
SETUP = ['python -m pip install -e ".[plot]" && sphframe run examples/dam_break_2d.yaml',
         'python -m pip install -e ".[test]" -e tests/demo_plugin_dist && python -m pytest']


def test_readme_is_short_and_starts_with_the_two_setup_commands():
    text = README.read_text()
    assert len(text.splitlines()) <= 120
    first_commands = [c for c in shell_commands(text)][:4]
    assert first_commands == [part.strip() for line in SETUP for part in line.split("&&")]
    for line in SETUP:
        assert text.count(line) == 1, line
    ci = (ROOT / ".ci" / "run").read_text().strip().splitlines()[-1]
    assert ci == SETUP[1], "the README's test command and .ci/run's must stay identical"


def test_readme_shows_a_picture_that_exists():
    text = README.read_text()
    pictures = [p for p in text.split("](")[1:] if p.split(")")[0].endswith(".png")]
    assert pictures
    for p in pictures:
        path = ROOT / p.split(")")[0]
        assert path.exists() and path.stat().st_size < 400_000, path


def test_readme_links_name_files_that_exist():
    import re

    text = README.read_text()
    links = re.findall(r"\]\(([^)#\s]+)\)", text)
    assert len(links) >= 10
    for path in links + re.findall(r"`((?:docs|examples)/[\w./-]+\.(?:md|yaml|py))`", text):
        if not path.startswith("http"):
            assert (ROOT / path).exists(), path


def test_every_readme_command_runs_as_written(tmp_path: Path):
    text = README.read_text()
    work = copy_examples(tmp_path)
    ran = run_commands(shell_commands(text), work)
    assert ["sphframe", "run", "examples/dam_break_2d.yaml"] in [a[:3] for a in ran]
    assert any(a[:2] == ["sphframe", "analyse"] for a in ran)
    for path in named_outputs(text):
        assert (work / path).exists(), f"README.md names {path}, which its commands did not write"
