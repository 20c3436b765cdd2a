"""Empty two cups into the bin in turn, setting each down.

One package per task: its registry entry names ``task:TASK``; the scene's MJCF is in ``lfd_sim/assets/``.

- ``task``: the registered task.
- ``scene``: the two cups, the bin and their placements.
- ``score``: success read from the physical state.
- ``teacher``: the scripted operator and the trial's rollout.
"""
