"""Running trials and looking into them.

- ``trials``: one trial anywhere (spec -> plan -> physics -> record); ``harness``: many trials, resumable,
  parallel, over demonstration sets; ``dask_backend``: the harness's trials on a Dask cluster.
- ``report``, ``html_report``: a run's summary.json/md and report.html.
- ``replay``, ``diagnose``: a trial's states back into the scene, and what happened in it.
"""
