"""The figure eight (thesis section 4.2, experiment I).

One package per task: its registry entry names ``task:TASK``; the scene's MJCF is in ``lfd_sim/assets/``.

- ``task``: the registered task: conditions, trial, playback.
- ``score``: the ideal curve and an executed path's score against it.
- ``teacher``: the scripted operator who guides the arm along the curve.
"""
