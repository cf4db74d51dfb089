"""Fuzzing the scenario loader: every malformed input ends in a valid Scenario or a readable ScenarioError.

Hypothesis drives the mutations of ``drake_mapp.testing.fuzz`` (wrong types, NaN, infinities, negative and huge
numbers, missing and unknown keys, bad and clashing names, non-convex polygons, regions out of bounds or in
obstacles) and also writes values and YAML text of its own. ``check_case`` is the oracle: a case that loads
must round-trip through ``scenario_to_dict``; a case that is refused must list problems that each name
source, field and what is valid; any other exception is a failure.

Size: ``DRAKE_MAPP_FUZZ_EXAMPLES`` examples per test (default 100, 1-2 s each; 500 fixed cases over the five
tests). The large run is the benchmark's (``python benchmarks/bench_reliability.py``: 5000 malformed files by
the same mutations), or ``DRAKE_MAPP_FUZZ_EXAMPLES=5000 pytest tests/scenario/test_fuzz.py``;
``DRAKE_MAPP_FUZZ_RANDOM=1`` draws new examples each run instead of the fixed (derandomized) ones.
"""

from __future__ import annotations

import atexit
import copy
import os
import shutil
import tempfile
from functools import partial
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from drake_mapp.exceptions import ScenarioError
from drake_mapp.scenario import load_scenario, scenario_from_dict
from drake_mapp.testing.fuzz import (
    YAML_TOKENS,
    base_scenario_dicts,
    check_case,
    fuzz_scenario_loading,
    garbage_yaml,
    mutate_scenario,
)
from drake_mapp.testing.mutations import dump_yaml

EXAMPLES = int(os.environ.get("DRAKE_MAPP_FUZZ_EXAMPLES", "100"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    database=None,
    derandomize=os.environ.get("DRAKE_MAPP_FUZZ_RANDOM", "") == "",
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)
BASES = base_scenario_dicts()
# The characters of ``st.text()``'s default alphabet (``characters(codec="utf-8")``: every code point but the
# surrogates), the same set and so the same examples, without hypothesis building its UTF-8 table from every
# code point (6.5 s of CPU on a fresh checkout, before it is cached in .hypothesis/).
UNICODE = st.characters(exclude_categories=("Cs",))


def _paths(node, prefix=()):
    if isinstance(node, dict):
        items = node.items()
    elif isinstance(node, list):
        items = enumerate(node)
    else:
        return []
    found = []
    for key, child in items:
        found.append((*prefix, key))
        found += _paths(child, (*prefix, key))
    return found


PATHS = [(index, path) for index, base in enumerate(BASES) for path in _paths(base)]

ANY_VALUE = st.recursive(
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(UNICODE, max_size=12),
    lambda children: (
        st.lists(children, max_size=4) | st.dictionaries(st.text(UNICODE, max_size=6), children, max_size=3)
    ),
    max_leaves=8,
)


def assert_ends_well(load) -> str:
    outcome, violation = check_case(load)
    assert violation is None, violation
    assert outcome in ("loaded", "refused")
    return outcome


# One folder for every case file, each written over the last (a folder made and removed per example cost
# 4-8 ms here: more than most cases take to load).
CASES = Path(tempfile.mkdtemp(prefix="drake_mapp_fuzz_"))
atexit.register(shutil.rmtree, CASES, ignore_errors=True)


def _load_text(text: str, suffix: str = ".yaml") -> str:
    path = CASES / f"case{suffix}"
    path.write_text(text, encoding="utf-8")
    return assert_ends_well(partial(load_scenario, path))


@FUZZ
@given(base=st.sampled_from(range(len(BASES))), rng=st.randoms(use_true_random=False))
def test_mutated_scenarios_end_well(base, rng):
    data, _ = mutate_scenario(BASES[base], rng)
    assert_ends_well(partial(scenario_from_dict, data, source="fuzz.yaml"))


@FUZZ
@given(base=st.sampled_from(range(len(BASES))), rng=st.randoms(use_true_random=False))
def test_mutated_scenario_files_end_well(base, rng):
    data, _ = mutate_scenario(BASES[base], rng)
    _load_text(dump_yaml(data))  # libyaml's emitter, as the loader parses with libyaml: a quarter of the time


@FUZZ
@given(where=st.sampled_from(PATHS), value=ANY_VALUE, also=st.booleans())
def test_any_value_anywhere_ends_well(where, value, also):
    index, path = where
    data = copy.deepcopy(BASES[index])
    parent = data
    for key in path[:-1]:
        parent = parent[key]
    parent[path[-1]] = value
    if also:  # and a second fault elsewhere, so the report has to collect both
        data["vehicles"] = [{"name": "v", "speed": float("nan")}]
    outcome = assert_ends_well(partial(scenario_from_dict, data, source="fuzz.yaml"))
    if also:
        assert outcome == "refused"


@FUZZ
@given(text=st.lists(st.sampled_from(YAML_TOKENS), max_size=40).map("".join) | st.text(UNICODE, max_size=200))
def test_garbage_text_ends_well(text):
    _load_text(text)


@FUZZ
@given(base=st.sampled_from(range(len(BASES))), rng=st.randoms(use_true_random=False))
def test_damaged_yaml_files_end_well(base, rng):
    _load_text(garbage_yaml(rng, BASES[base]))


def test_dangerous_yaml_is_refused_not_run(tmp_path):
    marker = tmp_path / "ran"
    for text in [
        f"!!python/object/apply:os.system ['touch {marker}']",
        "!!python/name:os.system",
        "a: &a [*a, *a]\nb: *a\n",
        "[" * 5000,
        "a: " + "x" * 2_000_000,
    ]:
        outcome = _load_text(text)
        assert outcome == "refused"
    assert not marker.exists()


def test_non_utf8_file_is_refused(tmp_path):
    path = tmp_path / "binary.yaml"
    path.write_bytes(b"\xff\xfe\x00bounds")
    try:
        load_scenario(path)
    except ScenarioError as error:
        assert "UTF-8" in str(error) and str(path) in str(error)
    else:
        raise AssertionError("a binary file loaded")


def test_benchmark_harness_counts():
    report = fuzz_scenario_loading(60, seed=3)
    assert report.tried == 60 and report.loaded + report.refused == 60
    assert report.violations == ()
    assert report.refused > 0
