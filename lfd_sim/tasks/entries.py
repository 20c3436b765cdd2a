"""The entries of a trial's condition, typed: each key's unit, what it is and how a person reads it.

A trial's condition is the JSON object a worker plays the trial from: where the objects stand, and
the values a :class:`~lfd_sim.tasks.conditions.Level` realised for it (:meth:`Task.vary
<lfd_sim.tasks.base.Task.vary>`, :meth:`Task.perturb <lfd_sim.tasks.base.Task.perturb>`). Each key
is an :class:`Entry` of :data:`ENTRIES`, "{object}" standing for an object's name, and
:func:`describe_condition` (the report's "condition" column) says every entry as its table tells it:
its unit is the entry's, not guessed from the key. tests/tasks/test_knobs.py checks that every key any
registered task draws at any level has its entry, and docs/topics/conditions.md lists them
(:func:`entry_markdown`).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

Condition = dict[str, Any]
KINDS = ("position", "told", "largest", "factor", "angle", "length", "value", "moment", "part")


@dataclass(frozen=True)
class Entry:
    """One entry of a trial's condition.

    key: the key, "{object}" standing for an object's name (``cup_xy``, ``perceived_trash_xy``);
    unit: the stored value's unit ("m", "rad", "N", "s"; "factor": a quantity's scale; "fraction";
    "": a name, an index or a count); means: what it is, in a line; kind: how the readable list says
    it (:data:`KINDS`): "position" (x, y) in cm; "told" the offset from the object's true position in mm;
    "largest" a list of errors by its largest magnitude (mm, deg); "factor" as x1.05; "angle" in
    degrees; "length" in mm; "value" as it is; "moment" a perturbation said with its parts (size,
    direction, when); "part" said with its moment."""

    key: str
    unit: str
    means: str
    kind: str

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"entry {self.key!r}: kind {self.kind!r}; expected one of {KINDS}")

    def match(self, key: str) -> str | None:
        """The object's name if ``key`` is this entry ("" for a key without "{object}"), else None."""
        if "{object}" not in self.key:
            return "" if key == self.key else None
        head, tail = self.key.split("{object}")
        m = re.fullmatch(re.escape(head) + r"([a-z][a-z0-9_]*?)" + re.escape(tail), key)
        return m.group(1) if m else None


ENTRIES: tuple[Entry, ...] = (  # the first entry a key matches is its own
    Entry("perceived_{object}_xy", "m", "where a method is told the object stands (its true place plus the perception error)", "told"),
    Entry("{object}_xy", "m", "where the object stands on the table (x, y)", "position"),
    Entry("{object}_yaw_rad", "rad", "the object turned about the vertical", "angle"),
    Entry("{object}_size_scale", "factor", "the object's horizontal size (the held cup's diameter, the bin's width)", "factor"),
    Entry("{object}_mass_scale", "factor", "the held object's mass and inertia", "factor"),
    Entry("friction_scale", "factor", "the friction of the finger pads on the held object", "factor"),
    Entry("wall_height_m", "m", "the wall's height", "length"),
    Entry("link_length_error_m", "m", "each calibrated link's length error (shoulder height, L1, L2, wrist)", "largest"),
    Entry("joint_zero_error_rad", "rad", "each joint's zero error", "largest"),
    Entry("gravcomp", "fraction", "the fraction of the moving links' weight compensated", "value"),
    Entry("profile", "", "the teacher profile of the trial's own demonstrations", "value"),
    Entry("push_at_s", "s", "when the push on the wrist starts", "moment"),
    Entry("push_force_n", "N", "the push's horizontal force (x, y)", "part"),
    Entry("push_duration_s", "s", "how long the push lasts", "part"),
    Entry("cup_shift_at_s", "s", "when the cup is moved on the table", "moment"),
    Entry("cup_shift_m", "m", "how far the cup is moved (x, y)", "part"),
    Entry("bin_shift_after_lift_s", "s", "when the bin is moved, after the cup is lifted", "moment"),
    Entry("bin_shift_m", "m", "how far the bin is moved (x, y)", "part"),
    Entry("shape", "", "the LASA shape written", "value"),
    Entry("held_out", "", "the LASA demonstration held out and scored against", "value"),
    Entry("n_demos", "", "how many demonstrations the trial records or learns from", "value"),
    Entry("demo_seed", "", "the seed of the trial's own demonstrations", "value"),
)


def entry(key: str) -> tuple[Entry, str] | None:
    """The entry ``key`` is and its object's name, or None for a key no entry describes."""
    for e in ENTRIES:
        name = e.match(key)
        if name is not None:
            return e, name
    return None


def _words(stem: str) -> str:
    return stem.replace("_", " ").strip()


def _number(value: float, unit: str) -> str:
    return f"{value:.3g} {unit}".rstrip()


def _toward(v: Any) -> str:
    """A horizontal vector's direction (its azimuth from world +x, anticlockwise)."""
    v = np.asarray(v, dtype=float)
    return f"toward {np.rad2deg(np.arctan2(v[1], v[0])):.0f} deg"


_MOMENTS: dict[str, Callable[[Condition], str]] = {
    "push_at_s": lambda c: (f"push {np.linalg.norm(c['push_force_n']):.3g} N {_toward(c['push_force_n'])} for "
                            f"{c['push_duration_s']:.3g} s at t = {c['push_at_s']:.2f} s"),
    "cup_shift_at_s": lambda c: (f"cup moved {1e3 * np.linalg.norm(c['cup_shift_m']):.1f} mm "
                                 f"{_toward(c['cup_shift_m'])} at t = {c['cup_shift_at_s']:.2f} s"),
    "bin_shift_after_lift_s": lambda c: (f"bin moved {1e3 * np.linalg.norm(c['bin_shift_m']):.1f} mm "
                                         f"{_toward(c['bin_shift_m'])} "
                                         f"{c['bin_shift_after_lift_s']:.2f} s after the lift"),
}
_SCALE = {"m": (1e3, "mm"), "rad": (float(np.rad2deg(1.0)), "deg")}  # a stored unit -> as a person reads it


def _say(e: Entry, name: str, key: str, value: Any, condition: Condition) -> str | None:
    """One entry as the readable list says it (None: said with another entry)."""
    if e.kind == "part":
        return None
    if e.kind == "moment":
        return _MOMENTS[key](condition)
    if e.kind == "told" and f"{name}_xy" in condition:
        off = 1e3 * (np.asarray(value, dtype=float) - np.asarray(condition[f"{name}_xy"], dtype=float))
        return f"{name} told {off[0]:+.1f}, {off[1]:+.1f} mm off"
    if e.kind in ("position", "told"):  # a told position without its true one: where it was told
        return f"{key[:-3]} at ({100 * value[0]:.1f}, {100 * value[1]:.1f}) cm"
    if e.kind == "largest":
        scale, unit = _SCALE[e.unit]
        big = max(abs(float(v)) for v in value)
        return f"{_words(key[: -len(e.unit) - 1])} up to {_number(scale * big, unit)}"
    if e.kind == "factor":
        return f"{_words(key[: -len('_scale')])} x{value:.2f}"
    if e.kind == "angle":
        return f"{_words(key[: -len('_rad')])} {np.rad2deg(value):.1f} deg"
    if e.kind == "length":
        return f"{_words(key[: -len('_m')])} {1e3 * value:.1f} mm"
    return f"{_words(key)} {value:.3g}" if isinstance(value, float) else f"{_words(key)} {value}"


def describe_condition(condition: Condition) -> str:
    """``condition`` as "name value; ..." for people, each entry as :data:`ENTRIES` says it (positions
    in cm, errors and lengths in mm, angles in degrees, scales as factors, a perturbation as its size,
    direction and moment); a key no entry describes as its name and value."""
    parts = []
    for key, value in condition.items():
        found = entry(key)
        if found is None:
            parts.append(f"{_words(key)} {value:.3g}" if isinstance(value, float) else f"{_words(key)} {value}")
            continue
        said = _say(*found, key, value, condition)
        if said is not None:
            parts.append(said)
    return "; ".join(parts)


def entry_markdown() -> str:
    """The table of a trial's condition entries for docs/topics/conditions.md (markdown)."""
    rows = ["| key | unit | what it is |", "|---|---|---|"]
    rows += [f"| `{e.key}` | {e.unit or '-'} | {e.means} |" for e in ENTRIES]
    return "\n".join(rows) + "\n"
