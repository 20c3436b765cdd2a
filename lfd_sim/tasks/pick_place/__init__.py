"""Grasp the cup and set it down on the coaster, with or without a wall between.

One package per task: its registry entry names ``task:TASK``; its scenes' MJCF, ``cup_coaster.xml`` and
``cup_coaster_wall.xml`` (which includes the first), lie beside it (they include the arm and the room
from ``lfd_sim/assets/``).

- ``task``: the registered tasks (``TASK`` and ``WALL_TASK``).
- ``scene``: the cup, the coaster, the wall and their placements.
- ``score``: success read from the physical state.
- ``teacher``: the scripted operator and the trial's rollout.
"""
