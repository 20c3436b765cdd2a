"""Studies built on the harness: many evaluations, one table or figure.

- ``experiment``: the thesis's two experiments end to end; ``lasa``: Experiment III on the LASA shapes.
- ``sweeps``, ``factors``: success against one knob, the levels and each factor alone.
- ``suite``: every task at a level; ``data_efficiency``: success against the number of demonstrations.
- ``compare``: a method against ``full`` across levels; ``stale``: which results pages a change of build makes stale.
"""
