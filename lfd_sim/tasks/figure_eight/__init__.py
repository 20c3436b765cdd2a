"""The figure eight (thesis section 4.2, experiment I).

One package per task: its registry entry names ``task:TASK``; its scene's MJCF, ``figure_eight.xml``, lies beside
it (it includes the arm and the room from ``lfd_sim/assets/``).

- ``task``: the registered task: conditions, trial, playback.
- ``score``: the ideal curve and an executed path's score against it.
- ``teacher``: the scripted operator who guides the arm along the curve.
"""
