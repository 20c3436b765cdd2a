"""Grasp the cup and empty its balls into the bin (thesis section 4.3, experiment II).

One package per task: its registry entry names ``task:TASK``; its scene's MJCF stays in ``lfd_sim/assets/``
(``cup_trash.xml``, beside the arm's ``katana.xml``: the paths the project's mission names).

- ``task``: the registered task: conditions, trial, playback.
- ``scene``: the cup, the bin and their placements.
- ``score``: success read from the physical state.
- ``teacher``: the scripted operator and the trial's rollout.
"""
