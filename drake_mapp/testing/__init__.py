"""Helpers for tests and benchmarks, outside the core stages.

- ``drake_mapp.testing.worlds``: seeded random worlds (solvable or with a built-in reason not to be) and
  degenerate maps;
- ``drake_mapp.testing.fuzz``: malformed-scenario fuzzing and the independent whole-mission check.
"""
