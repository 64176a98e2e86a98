"""Inputs are bounded before they are expanded: YAML alias bombs, deep nesting, too many values,
integers past the digit limit, python tags, and FIFOs are each refused in one line (exit 2, no
traceback), in every entry point that reads them: experiment files (YAML, TOML), sweep files,
``--set``, ``--grid`` and ``--metric``.  The time limits below are guards against a refusal that
first expands the input (minutes), not benchmarks."""
from __future__ import annotations

import os
import threading
import time

import pytest

from conftest import ROOT
from sphframe.cli import main
from sphframe.limits import MAX_INT_DIGITS, MAX_NESTING, MAX_VALUES

BASE = """name: tank
dx: 0.02
scene:
- {type: tank, lower: [0.0, 0.0], upper: [0.4, 0.4]}
- {type: fluid_block, lower: [0.0, 0.0], upper: [0.2, 0.2]}
time: {end: 0.01, output_interval: 0.005}
"""
# nine levels of nine aliases each: 9**9 (387 million) values once expanded, 90 in the text
LEVELS = "a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
    f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]\n" for i in range(1, 10))
BOMB = "anchors:\n" + "".join("  " + line for line in LEVELS.splitlines(True))
HUGE = "1" * 5000  # past Python's int-string limit (4,300 digits): a ValueError deep in a parser
LONG = "1" * (MAX_INT_DIGITS + 1)  # within Python's limit, past sphframe's


def refused(capsys, argv, *fragments, within: float = 30.0):
    """The CLI exits 2 with one `error:` line naming every fragment, no traceback, within ``within`` s."""
    t0 = time.perf_counter()
    code = main([str(a) for a in argv])
    took = time.perf_counter() - t0
    out, err = capsys.readouterr()
    assert code == 2, f"exit {code}; stdout: {out[-400:]!r}; stderr: {err[-400:]!r}"
    assert err.startswith("error:") and "Traceback" not in err and err.count("\n") == 1, err
    for fragment in fragments:
        assert fragment in err, f"{fragment!r} not in {err!r}"
    assert took < within, f"refused after {took:.1f} s: {err}"
    return err


def write(tmp_path, text, name="exp.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


# ---- YAML: aliases, nesting, values ------------------------------------------------------------------
@pytest.mark.parametrize("where,text", [
    ("probes", BASE + BOMB + "probes: *a9\n"),
    ("probes", BASE + BOMB + "probes: [{type: gauge, x: *a9, interval: 0.01}]\n"),
    ("scene", BASE.replace("scene:\n", "scene_unused:\n") + BOMB + "scene: *a9\n"),
    ("anchors", BASE + BOMB),  # under a key validation would refuse anyway: refused before it
])
def test_alias_bombs_are_refused_before_they_expand(tmp_path, capsys, where, text):
    err = refused(capsys, ["validate", write(tmp_path, text)], "exp.yaml", "cannot parse",
                  f"more than {MAX_VALUES:,} values", "aliases")
    assert f"{where} holds more than" in err, err


def test_aliases_within_the_limits_still_work(tmp_path, capsys):
    text = BASE.replace("lower: [0.0, 0.0], upper: [0.4, 0.4]", "lower: &origin [0.0, 0.0], upper: [0.4, 0.4]")
    text = text.replace("{type: fluid_block, lower: [0.0, 0.0]", "{type: fluid_block, lower: *origin")
    assert main(["validate", str(write(tmp_path, text))]) == 0, capsys.readouterr().err


def test_an_alias_inside_its_own_anchor_is_refused(tmp_path, capsys):
    refused(capsys, ["validate", write(tmp_path, BASE + "probes: &p [*p]\n")], "alias refers to a list or mapping "
            "that contains it")


def test_nesting_past_the_limit_is_refused_naming_the_field(tmp_path, capsys):
    deep = "[" * (MAX_NESTING + 5) + "]" * (MAX_NESTING + 5)
    refused(capsys, ["validate", write(tmp_path, BASE + f"gravity: {deep}\n")], "gravity", "nested too deeply",
            f"more than {MAX_NESTING} levels")
    # nesting built by aliases, each anchor within the limit
    half = MAX_NESTING // 2 + 5
    text = BASE + "x-a: &a " + "[" * half + "1" + "]" * half + "\ngravity: " + "[" * half + "*a" + "]" * half + "\n"
    refused(capsys, ["validate", write(tmp_path, text)], "nested too deeply", "aliases")


def test_too_many_values_without_aliases(tmp_path, capsys):
    text = BASE + "probes: [" + ",".join(["0"] * (MAX_VALUES + 10)) + "]\n"
    refused(capsys, ["validate", write(tmp_path, text)], "probes holds more than", f"{MAX_VALUES:,} values")


def test_python_tags_are_refused_never_run(tmp_path, capsys):
    marker = tmp_path / "ran"
    text = BASE + f"x: !!python/object/apply:os.system ['touch {marker}']\n"
    refused(capsys, ["validate", write(tmp_path, text)], "python/object/apply")
    assert not marker.exists()


# ---- integers past the digit limit, in every entry point -----------------------------------------------
@pytest.mark.parametrize("digits", [HUGE, LONG], ids=["5000 digits", "101 digits"])
def test_huge_integer_in_yaml_and_toml(tmp_path, capsys, digits):
    refused(capsys, ["validate", write(tmp_path, BASE.replace("dx: 0.02", f"dx: {digits}"))], "dx",
            f"at most {MAX_INT_DIGITS} are allowed")
    toml = f'name = "tank"\ndx = {digits}\n[time]\nend = 0.01\n'
    err = refused(capsys, ["validate", write(tmp_path, toml, "exp.toml")], "exp.toml",
                  f"more than {MAX_INT_DIGITS} digits")
    assert "dx" in err or "line 2" in err


def test_huge_integer_in_set(capsys):
    refused(capsys, ["validate", ROOT / "examples" / "dam_break_2d.yaml", "--set", f"dx={HUGE}"], "--set dx",
            "5,000 digits")
    refused(capsys, ["validate", ROOT / "examples" / "dam_break_2d.yaml", "--set", f"scene.{HUGE}=1"], "--set",
            "not a valid index")


def test_huge_integer_in_grid_and_metric(tmp_path, capsys):
    exp = ROOT / "examples" / "dam_break_2d.yaml"
    out = ["--out", tmp_path / "sw"]
    refused(capsys, ["sweep", exp, "--grid", f"dx=0.01,{HUGE}", *out], "--grid dx", "5,000 digits")
    refused(capsys, ["sweep", exp, "--grid", "dx=0.01", "--metric", f"gauge_height:column=eta,n1={HUGE}", *out],
            "--metric gauge_height: n1", "5,000 digits")
    assert not (tmp_path / "sw").exists()  # refused before the sweep folder is made


@pytest.mark.parametrize("value,fragment", [
    ("!!python/object/apply:os.system [echo hi]", "python/object/apply"),
    ("!!python/name:os.system", "python/name"),
    ("[unclosed", "expected ',' or ']'"),
    ("@reserved", "cannot start any token"),
])
def test_metric_values_are_parsed_safely_in_one_line(tmp_path, capsys, value, fragment):
    refused(capsys, ["sweep", ROOT / "examples" / "dam_break_2d.yaml", "--grid", "dx=0.01", "--metric",
                     f"gauge_height:column={value}", "--out", tmp_path / "sw"], "--metric gauge_height: column",
            fragment)


@pytest.mark.parametrize("name,text", [
    ("sweep.yaml", f"experiment: {ROOT / 'examples' / 'dam_break_2d.yaml'}\ngrid: {{dx: [0.01, {HUGE}]}}\n"),
    ("sweep.toml", f"experiment = '{ROOT / 'examples' / 'dam_break_2d.yaml'}'\nworkers = {HUGE}\n[grid]\ndx = [0.01]\n"),
    ("sweep.yaml", f"experiment: {ROOT / 'examples' / 'dam_break_2d.yaml'}\n" + BOMB + "grid: {dx: *a9}\n"),
])
def test_bad_sweep_files(tmp_path, capsys, name, text):
    refused(capsys, ["sweep", write(tmp_path, text, name), "--out", tmp_path / "sw"], name, "cannot parse")


# ---- only regular files ------------------------------------------------------------------------------
def _in_thread(argv):
    """main(argv) in a daemon thread: (finished, exit code); a blocking open leaves finished False."""
    result = {}
    t = threading.Thread(target=lambda: result.setdefault("code", main([str(a) for a in argv])), daemon=True)
    t.start()
    t.join(10)
    return not t.is_alive(), result.get("code")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
@pytest.mark.parametrize("command", ["validate", "run", "sweep"])
def test_a_fifo_is_refused_not_waited_on(tmp_path, capsys, command):
    fifo = tmp_path / "exp.yaml"
    os.mkfifo(fifo)
    extra = ["--out", tmp_path / "sw"] if command == "sweep" else []
    finished, code = _in_thread([command, fifo, *extra])
    assert finished, f"sphframe {command} blocked on a FIFO"
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "is a FIFO (named pipe), not a regular file" in err, err


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_a_fifo_as_the_sweeps_experiment_is_refused(tmp_path, capsys):
    fifo = tmp_path / "base.yaml"
    os.mkfifo(fifo)
    sweep = write(tmp_path, f"experiment: {fifo}\ngrid: {{dx: [0.01]}}\n", "sweep.yaml")
    finished, code = _in_thread(["sweep", sweep, "--out", tmp_path / "sw"])
    assert finished, "the sweep blocked on its FIFO experiment"
    err = capsys.readouterr().err
    assert code == 2 and "base.yaml is a FIFO" in err and err.count("\n") == 1, err


def test_limits_are_documented():
    text = (ROOT / "docs" / "output.md").read_text()
    for value in (f"{MAX_VALUES:,}", f"{MAX_NESTING}", f"{MAX_INT_DIGITS}"):
        assert value in text


# ---- a damaged run file is not "locked" ----------------------------------------------------------------
def test_a_truncated_run_file_is_damaged_not_locked(tmp_path, capsys):
    """h5py's message for a truncated file names its "sblock": the file is reported damaged (and what
    to do), never as locked by another run; a file that is not HDF5 at all likewise."""
    from test_bad_inputs import _run_file

    from sphframe.run.output import held_by_writer

    raw = _run_file(tmp_path / "good.h5").read_bytes()
    bad = tmp_path / "bad.h5"
    bad.write_bytes(raw[:len(raw) // 2])
    for argv in (["analyse", bad], ["render", "--probes", bad, "-o", tmp_path / "frames"]):
        err = refused(capsys, argv, f"{bad} is damaged (truncated?): delete or restore it")
        assert "lock" not in err.replace("sblock", "")
    assert not held_by_writer(bad)
    bad.write_bytes(b"")
    refused(capsys, ["analyse", bad], f"{bad} is damaged or not an HDF5 file", "delete or restore it")


def test_a_run_file_another_process_writes_is_still_reported_locked(tmp_path, capsys):
    import subprocess
    import sys

    import h5py

    from test_bad_inputs import _run_file

    from sphframe.run.output import held_by_writer, is_locked

    held = _run_file(tmp_path / "held.h5")
    writer = subprocess.Popen([sys.executable, "-c", "import sys, h5py; f = h5py.File(sys.argv[1], 'a'); "
                               "print('open', flush=True); sys.stdin.read()", str(held)],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert writer.stdout.readline().strip() == "open"
        with pytest.raises(OSError) as caught:
            h5py.File(held, "r")
        assert is_locked(caught.value) and held_by_writer(held)
        exp = write(tmp_path, BASE)
        refused(capsys, ["run", exp, "-o", held, "--overwrite"], "is being written by another run")
    finally:
        writer.stdin.close()
        writer.wait(10)
    assert not held_by_writer(held)


# ---- paths the file system refuses -----------------------------------------------------------------
def test_a_name_too_long_for_the_file_system(tmp_path, capsys):
    long = "a" * 300
    refused(capsys, ["validate", tmp_path / f"{long}.yaml"], "cannot read experiment file", "File name too long")
    exp = write(tmp_path, BASE)
    refused(capsys, ["run", exp, "-o", tmp_path / f"{long}.h5"], "cannot create output file", "File name too long")
    refused(capsys, ["sweep", exp, "--grid", "dx=0.02", "--out", tmp_path / long], "--out", "File name too long")
    for command in (["analyse"], ["render"], ["render", "--probes"]):
        refused(capsys, [*command, tmp_path / f"{long}.h5"], "cannot read run file", "File name too long")


def test_a_results_table_that_is_a_folder(tmp_path, capsys):
    (tmp_path / "sw" / "results.csv").mkdir(parents=True)
    refused(capsys, ["sweep", write(tmp_path, BASE), "--grid", "dx=0.02", "--out", tmp_path / "sw", "--cached-only"],
            "results.csv is a folder", "give another --out")


def test_an_alias_bomb_in_set_is_refused_at_once(capsys):
    flow = "[&a0 [1, 1, 1, 1, 1, 1, 1, 1, 1], " + ", ".join(
        f"&a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)) + "]"
    refused(capsys, ["validate", ROOT / "examples" / "dam_break_2d.yaml", "--set", f"probes={flow}"], "--set probes",
            f"more than {MAX_VALUES:,} values", "aliases")


def test_resume_in_a_read_only_folder_is_refused_before_the_file_is_touched(tmp_path, monkeypatch):
    """(Through os.access, which this check uses: the suite may run as root, whom permissions do not stop.)"""
    from test_bad_inputs import _run_file

    import sphframe.run.output as output

    run = _run_file(tmp_path / "run.h5")
    before = run.read_bytes()
    real = os.access
    monkeypatch.setattr(output.os, "access", lambda p, mode: False if (p, mode) == (tmp_path, os.W_OK)
                        else real(p, mode))
    with pytest.raises(output.OutputError, match="its folder .* is read-only.*make the folder writable") as caught:
        output.OutputWriter(run, resume=True)
    assert "\n" not in str(caught.value) and run.read_bytes() == before
    monkeypatch.setattr(output.os, "access", real)
    output.OutputWriter(run, resume=True).f.close()  # a writable folder: reopened to append


# ---- numbers of the command line ---------------------------------------------------------------------
@pytest.mark.parametrize("argv,fragment", [
    (["analyse", "run.h5", "--n1", HUGE], "argument --n1: a number of 5,000 digits: at most 100 are allowed"),
    (["sweep", "exp.yaml", "--workers", "9" * 30], "argument --workers: 999999999999999999999999999999 is out of range"),
    (["render", "run.h5", "--dpi", "9" * 25], "argument --dpi:"),
    (["render", "run.h5", "--dpi", "100000"], "argument --dpi: 100000 is outside 10..1200"),
    (["run", "exp.yaml", "--progress-every", "1e999"], "argument --progress-every: 1e999 is not a finite number"),
    (["analyse", "run.h5", "--period", "nan"], "argument --period/-T: nan is not a finite number"),
    (["converge", "exp.yaml", "--dx", "0.1", "1" + "0" * 400], "is not a finite number"),
    (["analyse", "run.h5", "--n2", "two"], "argument --n2: expected a whole number, got 'two'"),
], ids=["int-digits", "int-64-bit", "dpi-64-bit", "dpi-range", "float-overflow", "nan", "float-from-int-text",
        "not-a-number"])
def test_numeric_options_out_of_range_are_one_line(capsys, argv, fragment):
    with pytest.raises(SystemExit) as caught:
        main(argv)
    err = capsys.readouterr().err
    assert caught.value.code == 2 and err.startswith("error: sphframe") and err.count("\n") == 1, err
    assert fragment in err and "Traceback" not in err and "usage:" not in err, err
    assert len(err) < 300, err  # the value is shortened, not echoed
