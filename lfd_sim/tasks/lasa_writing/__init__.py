"""The arm writes a LASA handwriting shape.

One package per task: its registry entry names ``task:TASK``; it plays figure-eight's scene
(``lfd_sim/tasks/figure_eight/figure_eight.xml``).

- ``task``: the registered task and its score against the held-out stroke.
- ``teacher``: the writing plane and the operator who traces the human strokes.
"""
