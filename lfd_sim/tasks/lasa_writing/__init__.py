"""The arm writes a LASA handwriting shape.

One package per task: its registry entry names ``task:TASK``; the scene's MJCF is in ``lfd_sim/assets/``.

- ``task``: the registered task and its score against the held-out stroke.
- ``teacher``: the writing plane and the operator who traces the human strokes.
"""
