"""Empty two cups into the bin in turn, setting each down.

One package per task: its registry entry names ``task:TASK``; its scene's MJCF, ``two_cups.xml``, lies beside it
(it includes the arm and the room from ``lfd_sim/assets/``).

- ``task``: the registered task.
- ``scene``: the two cups, the bin and their placements.
- ``score``: success read from the physical state.
- ``teacher``: the scripted operator and the trial's rollout.
"""
