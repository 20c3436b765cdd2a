"""lfd-sim stale: which results pages a change of a scene or a version makes stale."""

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from lfd_sim.commands.stale import main
from lfd_sim.core.versions import scenes, versions
from lfd_sim.studies import stale

ROOT = Path(__file__).resolve().parents[2]


def _checkout(tmp_path: Path, sources: dict[str, dict | None], pages: dict[str, str]) -> Path:
    (tmp_path / "docs" / "results").mkdir(parents=True)
    (tmp_path / "docs" / "figures").mkdir()
    for name, built in sources.items():
        data = {"task": "grasp-empty", "results": {}}
        if built is not None:
            data["versions"] = built
        (tmp_path / "docs" / "figures" / name).write_text(json.dumps(data))
    for name, text in pages.items():
        (tmp_path / "docs" / "results" / name).write_text(text)
    return tmp_path


def test_pages_are_current_stale_or_unchecked_with_the_reason(tmp_path, capsys):
    now = versions()
    other_physics = {**now, "mujoco": "4.0.1"}
    other_scene = {**now, "scenes": {**now["scenes"], "cup_trash": "000000000000"}}
    other_arm_only = {**now, "scenes": {**now["scenes"], "peg_hole": "000000000000"}}  # not a grasp-empty scene
    root = _checkout(tmp_path, {"now.json": now, "mj.json": other_physics, "scene.json": other_scene,
                                "peg.json": other_arm_only, "none.json": None},
                     {"a.md": "# A\n<!-- results: docs/figures/now.json docs/figures/peg.json -->\n<!-- build -->\n<!-- /build -->\n",
                      "b.md": "# B\n<!-- results: docs/figures/now.json docs/figures/mj.json -->\n",
                      "c.md": "# C\n<!-- results: docs/figures/scene.json -->\n",
                      "d.md": "# D\n<!-- results: docs/figures/none.json -->\n", "e.md": "# E\n| 10/10 |\n"})
    got = {p.path: p for p in (stale.check_page(root, rel) for rel in stale.pages(root))}
    assert got["docs/results/a.md"].state == "current"
    assert got["docs/results/b.md"].state == "stale" and "mujoco 4.0.1 -> " in got["docs/results/b.md"].reasons[0]
    assert got["docs/results/c.md"].state == "stale" and "scene cup_trash changed" in got["docs/results/c.md"].reasons[0]
    assert got["docs/results/d.md"].state == "unchecked" and "records no build" in got["docs/results/d.md"].reasons[0]
    assert got["docs/results/e.md"].state == "unchecked" and "names no source" in got["docs/results/e.md"].reasons[0]
    assert main(["--root", str(root), "--strict", "--write"]) == 1
    assert "5 pages: 1 current, 2 stale, 2 unchecked" in capsys.readouterr().out
    page = (root / "docs" / "results" / "a.md").read_text()
    assert f"MuJoCo {now['mujoco']}" in page and "Current with this build." in page and page.endswith("<!-- /build -->\n")
    assert main(["--root", str(root)]) == 0  # without --strict: a report, not a failure


def test_a_tasks_page_in_its_package_is_read_where_it_names_its_sources(tmp_path):
    root = _checkout(tmp_path, {"now.json": versions()}, {})
    for task, text in {"a": "# A\n<!-- results: docs/figures/now.json -->\n", "b": "# B, no measured number\n"}.items():
        (root / "lfd_sim" / "tasks" / task).mkdir(parents=True)
        (root / "lfd_sim" / "tasks" / task / "page.md").write_text(text)
    assert stale.pages(root) == ["lfd_sim/tasks/a/page.md"]
    assert stale.check_page(root, "lfd_sim/tasks/a/page.md").state == "current"


def test_the_scenes_at_a_commit_are_read_from_git_as_the_build_hashes_them():
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True)
    if head.returncode != 0:
        pytest.skip("not a git checkout")
    dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "lfd_sim/assets", "lfd_sim/tasks"],
                           capture_output=True, text=True).stdout.strip()
    if dirty:
        pytest.skip("the scenes have uncommitted changes")
    assert stale.scenes_at(ROOT, head.stdout.strip()) == scenes()
    assert stale.scenes_at(ROOT, "0" * 40) is None


def test_the_scenes_at_a_commit_are_read_from_either_layout(tmp_path):
    """Older commits hold every scene in lfd_sim/assets/; now a task's scene lies in its package and
    includes ../../assets/katana.xml. Both give the build's hashes, for every scene that MODELS names."""
    from lfd_sim.core.versions import SCENE_FILES
    from lfd_sim.sim.model import MODELS

    def commit(repo: Path, flat: bool) -> str:  # this checkout's scenes in a git repository of their own
        for src in (f for pattern in SCENE_FILES for f in (ROOT / "lfd_sim").glob(pattern)):
            rel = src.relative_to(ROOT)
            dest = repo / (Path("lfd_sim/assets") / rel.name if flat else rel)
            dest.parent.mkdir(parents=True, exist_ok=True)
            dest.write_bytes(src.read_bytes().replace(b'file="../../assets/', b'file="') if flat else src.read_bytes())
        git = ["git", "-C", str(repo), "-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"]
        for args in (["init", "-q"], ["add", "-A"], ["commit", "-qm", "scenes"]):
            subprocess.run(git + args, check=True, capture_output=True)
        return subprocess.run(git + ["rev-parse", "HEAD"], check=True, capture_output=True, text=True).stdout.strip()

    if shutil.which("git") is None:
        pytest.skip("no git")
    assert set(scenes()) == {Path(f).stem for f in MODELS.values()} | {"scene_common"}
    for flat in (True, False):
        assert stale.scenes_at(tmp_path / str(flat), commit(tmp_path / str(flat), flat)) == scenes()


def test_a_root_without_docs_is_refused(tmp_path):
    from lfd_sim.core.cli import CliError

    with pytest.raises(CliError, match="has no docs/ folder"):
        main(["--root", str(tmp_path)])


def test_a_camera_or_a_comment_keeps_a_scenes_hash_and_a_physics_change_does_not():
    from lfd_sim.core.versions import scene_hash

    base = b'<mujoco><option timestep="0.002"/><worldbody><geom size="1"/></worldbody></mujoco>'
    with_camera = base.replace(b"<worldbody>", b'<worldbody><!-- a view --><camera name="agentview" pos="1 0 1"/>')
    assert scene_hash(with_camera) == scene_hash(base)
    assert scene_hash(base.replace(b"0.002", b"0.001")) != scene_hash(base)


def test_a_source_whose_points_record_their_builds_is_checked_point_by_point(tmp_path):
    """factors.json keeps a build per point, not one at the top: every point's is checked."""
    now = versions()
    (tmp_path / "docs" / "results").mkdir(parents=True)
    (tmp_path / "docs" / "figures").mkdir()
    points = {"levels": [{"label": "nominal", "versions": now}, {"label": "hard", "versions": {**now, "numpy": "1.26.4"}}]}
    (tmp_path / "docs" / "figures" / "factors.json").write_text(json.dumps(points))
    (tmp_path / "docs" / "results" / "d.md").write_text("<!-- results: docs/figures/factors.json -->\n")
    page = stale.check_page(tmp_path, "docs/results/d.md")
    assert page.state == "stale" and page.reasons == [f"docs/figures/factors.json: numpy 1.26.4 -> {now['numpy']}"]


def test_a_source_measured_on_a_tested_set_of_its_own_is_current(tmp_path):
    """The environment with LeRobot pins its own numpy and scipy (constraints-lerobot.txt): a result
    measured there is this build's; one measured on a set no constraints file names is not."""
    now = versions()
    lerobot = {**now, "numpy": "9.2.6", "scipy": "9.18.1"}  # versions no environment has: the test runs in either
    root = _checkout(tmp_path, {"lr.json": lerobot, "odd.json": {**now, "numpy": "1.26.4"}},
                     {"a.md": "# A\n<!-- results: docs/figures/lr.json -->\n",
                      "b.md": "# B\n<!-- results: docs/figures/odd.json -->\n"})
    assert stale.check_page(root, "docs/results/a.md").state == "stale"  # no constraints file: not a tested set
    (root / "constraints-lerobot.txt").write_text(f"# the LeRobot set\nnumpy==9.2.6\nscipy==9.18.1  # pinned\ndm-control=={now['dm_control']}\n")
    assert stale.check_page(root, "docs/results/a.md").state == "current"
    odd = stale.check_page(root, "docs/results/b.md")
    assert odd.state == "stale" and odd.reasons == [f"docs/figures/odd.json: numpy 1.26.4 -> {now['numpy']}"]
