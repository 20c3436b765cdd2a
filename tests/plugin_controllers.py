"""The how-to's policy that returns a controller for its placement (docs/how-to/plug-in.md, "A controller
instead of a plan"), executed from the page itself: the code a reader copies is the code the tests play.

Imported by the harness through its import path (``plugin_controllers:learn``), as a user's module would be.
"""

import re
from pathlib import Path

PAGE = Path(__file__).resolve().parents[1] / "docs" / "how-to" / "plug-in.md"
_BLOCKS = re.findall(r"^```python[ \t]*\n(.*?)^```", PAGE.read_text(), re.S | re.M)
_EXAMPLE = [code for code in _BLOCKS if "class Tracker" in code]
if len(_EXAMPLE) != 1:
    raise RuntimeError(f"{PAGE}: expected one python block defining class Tracker, found {len(_EXAMPLE)}")

exec(compile(_EXAMPLE[0], str(PAGE), "exec"))  # defines Tracker and learn here
