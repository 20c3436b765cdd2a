"""Command lines: bad input gives one line on stderr, a non-zero exit, no traceback and no output."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def run(*args, cwd=ROOT):
    return subprocess.run([sys.executable, *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def assert_clean_failure(proc, *words):
    assert proc.returncode != 0
    assert "Traceback" not in proc.stderr
    last = proc.stderr.strip().splitlines()[-1]
    for w in words:
        assert w in last, proc.stderr


@pytest.mark.parametrize("script", ["experiments/figure_eight.py", "experiments/grasp_empty.py"])
def test_malformed_demos_file(tmp_path, script):
    bad = tmp_path / "demos.npz"
    bad.write_bytes(b"PK\x03\x04 truncated")
    out = tmp_path / "out"
    proc = run(script, "--demos", str(bad), "--out", str(out), "--no-video")
    assert_clean_failure(proc, "demos.npz")
    assert not any(p.is_file() and not p.name.startswith(".") for p in out.rglob("*"))


def test_missing_demos_file(tmp_path):
    proc = run("experiments/figure_eight.py", "--demos", str(tmp_path / "nope.npz"), "--out", str(tmp_path / "o"))
    assert_clean_failure(proc, "nope.npz")


def test_bad_arguments_exit_2():
    proc = run("experiments/grasp_empty.py", "--trials", "many")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and "--trials" in proc.stderr


def test_negative_numbers_are_named(tmp_path):
    proc = run("experiments/grasp_empty.py", "--trials", "0", "--out", str(tmp_path))
    assert_clean_failure(proc, "--trials")


def test_unwritable_output_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    proc = run("experiments/figure_eight.py", "--out", str(blocker / "sub"), "--no-video")
    assert_clean_failure(proc, "not writable")


def test_teach_cli_writes_a_valid_file(tmp_path):
    out = tmp_path / "d.npz"
    proc = run("-m", "lfd_sim.teach", "figure-eight", "--demos", "2", "--seed", "3", "--out", str(out),
               "--set", "gravcomp=0.9")
    assert proc.returncode == 0, proc.stderr
    assert "wrote" in proc.stdout and "2 demonstrations" in proc.stdout
    assert "[teach figure-eight] 2/2" in proc.stderr  # progress line
    assert "note: --set gravcomp=0.9 acts on trials, not on demonstrations" in proc.stderr  # said, not silent
    with np.load(out, allow_pickle=False) as f:
        assert int(f["format_version"]) == 1


def test_teach_refuses_a_profile_for_a_task_without_profiles(tmp_path):
    out = tmp_path / "d.npz"
    proc = run("-m", "lfd_sim.teach", "lasa-writing", "--profile", "worse", "--out", str(out))
    assert_clean_failure(proc, "--profile worse", "lasa-writing", "no profiles", "grasp-empty")
    assert not out.exists()


def test_wrong_task_file(tmp_path):
    out = tmp_path / "d.npz"
    assert run("-m", "lfd_sim.teach", "figure-eight", "--demos", "2", "--out", str(out)).returncode == 0
    proc = run("experiments/grasp_empty.py", "--demos", str(out), "--out", str(tmp_path / "o"), "--no-video")
    assert_clean_failure(proc, "figure-eight")
