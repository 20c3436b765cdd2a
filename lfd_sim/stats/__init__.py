"""Statistics of success rates, numbers in and numbers out (no simulation, no files).

- ``proportions``: one rate and a paired pair (Wilson's interval, McNemar's exact test, Newcombe's difference).
- ``clustered``: rates over demonstration sets (Korn-Graubard, Cochran-Mantel-Haenszel, the t-test over sets).
- ``power``: how many sets a verdict needs (the replication tables' simulation).
"""
