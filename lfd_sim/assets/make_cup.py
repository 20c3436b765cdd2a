"""Write the cup's staves and its 12 balls into the scenes that hold them (between the ``generated`` markers).

MuJoCo's ``<replicate>`` would place the same geoms, but it rotates one stave in floating point,
where this file has always had positions and angles rounded to 0.01 mm and 1e-5 rad (replicate's
staves differ by up to 3.2 um in position and 2.1e-6 in their quaternions). The simulation results
were computed with the rounded numbers, and contact order and rounding change them, so the numbers
are kept, and this script writes them: the same lines, byte for byte, as the hand-written file had.
Names are kept too (``cup``, ``cup_bottom``, ``ball00``..``ball11``; the staves have none), which
``lfd_sim.tasks.grasp_empty.task`` looks up.

    python lfd_sim/assets/make_cup.py          # rewrite the blocks in place, in every scene of SCENES
    python lfd_sim/assets/make_cup.py --check  # exit 1 when a file differs from what it would write

``cup_trash.xml`` (here) holds the cup and the balls, ``lfd_sim/tasks/pick_place/cup_coaster.xml`` the
same cup alone, ``lfd_sim/tasks/two_cups/two_cups.xml`` two such cups with their balls (``cup_a``,
``cup_a_bottom``, ``ball_a00``..``ball_a11`` and the same with ``b``).
Standard library only. tests/sim/test_model.py checks that the committed files are this script's output.
"""

from __future__ import annotations

import argparse
import functools
import math
import sys
from pathlib import Path

SCENE = Path(__file__).with_name("cup_trash.xml")
TASKS = Path(__file__).parents[1] / "tasks"  # the other scenes lie in their task packages
SCENES = {SCENE: ("cup", "balls"), TASKS / "pick_place" / "cup_coaster.xml": ("cup",),
          TASKS / "two_cups" / "two_cups.xml": ("cup_a", "balls_a", "cup_b", "balls_b")}  # file -> the blocks it holds

# The cup's default placement: 0.51 m from the base axis at azimuth 25 deg (inside the task's cup
# region; lfd_sim.tasks.grasp_empty.task moves it before every trial).
CUP_RADIUS_FROM_BASE = 0.51  # [m]
CUP_AZIMUTH = math.radians(25.0)  # [rad]
STAVES = 16
STAVE_RADIUS = 0.031  # [m] stave centre from the cup axis: 33 mm outer radius less half the 4 mm stave
STAVE_CENTRE_Z = 0.045  # [m] half the cup's 90 mm height
BALL_LAYERS = (0.0125, 0.0297, 0.0469)  # [m] ball centres: 4 mm bottom + 8 mm radius + 0.5 mm, then 16 + 1.2 mm apart
BALLS_PER_LAYER = 4
BALL_RADIUS_FROM_AXIS = 0.0088 * math.sqrt(2.0)  # [m] the corners of a 17.6 mm square (16 mm balls, 1.6 mm apart)


def _f(x: float) -> str:
    return f"{x:.5f}"


def cup_block(indent: str = "    ", name: str = "cup", radius: float = CUP_RADIUS_FROM_BASE,
              azimuth: float = CUP_AZIMUTH) -> list[str]:
    """The cup body ``name`` (its bottom plate ``<name>_bottom``) at ``radius`` [m] from the base axis and
    ``azimuth`` [rad]: bottom plate and ``STAVES`` staves at equal angles, the first on the cup's +x axis."""
    cx = radius * math.cos(azimuth)
    cy = radius * math.sin(azimuth)
    lines = [f'<body name="{name}" pos="{_f(cx)} {_f(cy)} 0" childclass="scene">',
             f'  <freejoint name="{name}"/>',
             '  <inertial pos="0 0 0.04" mass="0.06" diaginertia="6.9e-5 6.9e-5 5.8e-5"/>',
             f'  <geom name="{name}_bottom" type="cylinder" size="0.033 0.002" pos="0 0 0.002" material="cup"/>']
    for i in range(STAVES):
        a = 2.0 * math.pi * i / STAVES
        lines.append(f'  <geom class="cup_wall" pos="{_f(STAVE_RADIUS * math.cos(a))} {_f(STAVE_RADIUS * math.sin(a))} '
                     f'{STAVE_CENTRE_Z}" euler="0 0 {_f(a)}"/>')
    lines.append("</body>")
    return [indent + line for line in lines]


def balls_block(indent: str = "    ", prefix: str = "ball", radius: float = CUP_RADIUS_FROM_BASE,
                azimuth: float = CUP_AZIMUTH) -> list[str]:
    """12 free balls ``<prefix>00``..``<prefix>11`` in three layers of four around the axis of a cup at
    ``radius`` [m] and ``azimuth`` [rad], each layer turned 45 deg from the last."""
    cx = radius * math.cos(azimuth)
    cy = radius * math.sin(azimuth)
    lines = []
    for layer, z in enumerate(BALL_LAYERS):
        for j in range(BALLS_PER_LAYER):
            n = layer * BALLS_PER_LAYER + j
            a = math.pi / 4 * (1 + layer) + math.pi / 2 * j
            x = cx + BALL_RADIUS_FROM_AXIS * math.cos(a)
            y = cy + BALL_RADIUS_FROM_AXIS * math.sin(a)
            lines.append(f'<body name="{prefix}{n:02d}" pos="{_f(x)} {_f(y)} {_f(z)}">'
                         f'<freejoint name="{prefix}{n:02d}"/><geom class="ball"/></body>')
    return [indent + line for line in lines]


# two-cups (two_cups.xml): cup a and its balls at its default place, cup b and its balls at the mirror
# image; the bin between them (lfd_sim.tasks.two_cups.scene moves all three before every trial)
TWO_CUPS_RADIUS = 0.53  # [m]
TWO_CUPS_AZIMUTH = math.radians(38.0)  # [rad] cup a at +38 deg, cup b at -38 deg

BLOCKS = {"cup": cup_block, "balls": balls_block,
          "cup_a": functools.partial(cup_block, name="cup_a", radius=TWO_CUPS_RADIUS, azimuth=TWO_CUPS_AZIMUTH),
          "balls_a": functools.partial(balls_block, prefix="ball_a", radius=TWO_CUPS_RADIUS, azimuth=TWO_CUPS_AZIMUTH),
          "cup_b": functools.partial(cup_block, name="cup_b", radius=TWO_CUPS_RADIUS, azimuth=-TWO_CUPS_AZIMUTH),
          "balls_b": functools.partial(balls_block, prefix="ball_b", radius=TWO_CUPS_RADIUS, azimuth=-TWO_CUPS_AZIMUTH)}


def render(text: str, blocks: tuple[str, ...] = ("cup", "balls"), where: str = SCENE.name) -> str:
    """``text`` with each ``<!-- generated: NAME ... -->`` ... ``<!-- end generated: NAME -->`` block rewritten;
    ``blocks``: the names the file must hold (``where`` names it in errors)."""
    lines = text.splitlines(keepends=False)
    out: list[str] = []
    i = 0
    seen = set()
    while i < len(lines):
        line = lines[i]
        out.append(line)
        name = next((k for k in blocks if line.strip().startswith(f"<!-- generated: {k} ")), None)
        i += 1
        if name is None:
            continue
        end = f"<!-- end generated: {name} -->"
        while i < len(lines) and lines[i].strip() != end:
            i += 1
        if i == len(lines):
            raise ValueError(f"{where}: block {name!r} has no closing {end!r}")
        out.extend(BLOCKS[name]())
        out.append(lines[i])
        seen.add(name)
        i += 1
    missing = sorted(set(blocks) - seen)
    if missing:
        raise ValueError(f"{where}: no '<!-- generated: NAME (...) -->' marker for {missing}; expected {sorted(blocks)}")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare; exit 1 when the file is out of date")
    args = parser.parse_args(argv)
    stale = 0
    for scene, blocks in SCENES.items():
        old = scene.read_text()
        new = render(old, blocks, scene.name)
        if new == old:
            continue
        if args.check:
            print(f"{scene}: out of date; run python {Path(__file__).name}", file=sys.stderr)
            stale = 1
        else:
            scene.write_text(new)
    return stale


if __name__ == "__main__":
    sys.exit(main())
