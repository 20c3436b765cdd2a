"""What the table-top tasks share.

- ``task``: ``TabletopTask``: the start posture, the teacher hook, the placement in the condition.
- ``objects``: the grasped objects' conditions (size, mass, friction, perception error, moves during a trial).
- ``carry``: the carry monitor (lift, drop, slip, table force).
"""
