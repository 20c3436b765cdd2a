"""Running trials and looking into them.

- ``trials``: one trial anywhere (spec -> plan -> physics -> record); ``harness``: many trials, resumable,
  parallel (in processes or on Dask: :func:`lfd_sim.core.parallel.run_as_completed`), over demonstration sets.
- ``report``, ``html_report``: a run's summary.json/md and report.html.
- ``replay``, ``diagnose``: a trial's states back into the scene, and what happened in it.
"""
