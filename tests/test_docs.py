"""The documentation site builds without a broken link or reference, and every tutorial runs as written.

``mkdocs build --strict`` (MkDocs, the Material theme, the API reference by mkdocstrings from the
docstrings) fails on a missing page, a broken link or a name the reference cannot resolve. Each
tutorial's code blocks run top to bottom in an empty folder: a ``python`` block with a ``title`` is
written to that file (its folders made), the other ``python`` blocks are executed in one namespace (``bash`` blocks are
commands for the reader, not run here).
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TUTORIALS = sorted((ROOT / "docs" / "tutorials").glob("*.md"))
BLOCK = re.compile(r'^```python(?:[ \t]+title="(?P<title>[^"]+)")?[ \t]*\n(?P<code>.*?)^```', re.S | re.M)


def test_the_site_builds_strictly(tmp_path):
    pytest.importorskip("mkdocs")
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    assert (tmp_path / "site" / "reference" / "api" / "index.html").is_file()


def blocks(path: Path) -> list[tuple[str | None, str]]:
    return [(m.group("title"), m.group("code")) for m in BLOCK.finditer(path.read_text())]


def test_every_tutorial_has_code_to_run():
    assert TUTORIALS and all(any(title is None for title, _ in blocks(p)) for p in TUTORIALS)


RUNNER = """
import re, sys
from pathlib import Path
BLOCK = re.compile(sys.argv[2], re.S | re.M)
path = Path(sys.argv[1])
namespace = {"__name__": "__tutorial__"}
sys.path.insert(0, "")
for i, m in enumerate(BLOCK.finditer(path.read_text())):
    if m.group("title") is not None:
        Path(m.group("title")).parent.mkdir(parents=True, exist_ok=True)
        Path(m.group("title")).write_text(m.group("code"))
    else:
        exec(compile(m.group("code"), f"{path.name}, block {i + 1}", "exec"), namespace)
"""


@pytest.mark.slow
@pytest.mark.parametrize("path", TUTORIALS, ids=lambda p: p.stem)
def test_a_tutorial_runs_top_to_bottom(path, tmp_path):
    """In a process of its own, so what a tutorial registers (a task, a method) stays out of the other tests."""
    proc = subprocess.run([sys.executable, "-c", RUNNER, str(path), BLOCK.pattern], cwd=tmp_path,
                          capture_output=True, text=True, timeout=1200)
    assert proc.returncode == 0, proc.stderr[-4000:]
