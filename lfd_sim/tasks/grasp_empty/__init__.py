"""Grasp the cup and empty its balls into the bin (thesis section 4.3, experiment II).

One package per task: its registry entry names ``task:TASK``; the scene's MJCF is in ``lfd_sim/assets/``.

- ``task``: the registered task: conditions, trial, playback.
- ``scene``: the cup, the bin and their placements.
- ``score``: success read from the physical state.
- ``teacher``: the scripted operator and the trial's rollout.
"""
