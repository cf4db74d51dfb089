"""Helpers for tests and benchmarks, outside the core stages.

- ``drake_mapp.testing.worlds``: seeded random worlds (``random_worlds``: solvable or with a built-in reason
  not to be) and degenerate maps (``degenerate_worlds``);
- ``drake_mapp.testing.fuzz``: malformed-scenario fuzzing (the mutations in ``mutations``) and the independent
  whole-mission check (``mission_fuzz``).
"""
