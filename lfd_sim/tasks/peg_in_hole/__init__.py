"""Grasp the peg, push it into the block's hole, let go.

One package per task: its registry entry names ``task:TASK``; its scene's MJCF, ``peg_hole.xml``, lies beside
it (it includes the arm and the room from ``lfd_sim/assets/``).

- ``task``: the registered task.
- ``scene``: the peg, the block and their placements.
- ``score``: success read from the physical state.
- ``teacher``: the scripted operator and the trial's rollout.
"""
