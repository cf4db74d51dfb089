"""The package's architecture, checked on its source (drake_mapp.testing.architecture): no module imports from a
layer above its own or from ``tests``, no test imports another test, no family of modules written as a name
prefix, no module over about 400 lines."""

from pathlib import Path

from drake_mapp.testing.architecture import Layering, check_architecture

ROOT = Path(__file__).resolve().parents[1]

#: The layers, lowest first (README "Layout"; /work/shared/ARCHITECTURE.md). The package root
#: (``drake_mapp/__init__.py``, the public API) sits above them all.
LAYERS = Layering("drake_mapp", tuple(frozenset(layer) for layer in (
    {"exceptions", "status", "convex", "solvers", "environment", "progress", "lazy"},
    {"scenario"},
    {"geometry"},
    {"trajectory"},
    {"activity"},
    {"flight"},
    {"mission"},
    {"report", "plotting"},
    {"batch", "cli", "bench", "testing"},
)))

#: Violations known today, each with why it stays for now (str(Violation) -> reason). Keep this short: mend the
#: code rather than add to it.
KNOWN: dict[str, str] = {}


def test_the_package_keeps_its_architecture():
    found = {str(violation) for violation in check_architecture(ROOT, LAYERS, tests=ROOT / "tests")}
    new = sorted(found - set(KNOWN))
    assert not new, "architecture violations:\n" + "\n".join(new)
    mended = sorted(set(KNOWN) - found)
    assert not mended, "known violations no longer found (remove them from KNOWN):\n" + "\n".join(mended)


def test_every_public_name_is_where_its_module_says():
    """Each module's ``__all__`` names only what it holds (the facades' re-exports included)."""
    import importlib
    import pkgutil

    import drake_mapp

    for module in pkgutil.walk_packages(drake_mapp.__path__, "drake_mapp."):
        if module.name.endswith("__main__") or module.name in ("drake_mapp.activity.engines.lpg",):
            continue  # __main__ runs the CLI; lpg needs the lpg extra
        loaded = importlib.import_module(module.name)
        missing = [name for name in getattr(loaded, "__all__", ()) if not hasattr(loaded, name)]
        assert not missing, f"{module.name}.__all__ names {missing}, which it does not hold"


def test_benchmarks_do_not_import_tests():
    from drake_mapp.testing.architecture import imported_modules

    for path in sorted((ROOT / "benchmarks").glob("*.py")):
        for line, module in imported_modules(path, ROOT):
            assert module.split(".")[0] != "tests", f"{path.name}:{line} imports {module}"


#: Modules with logic and no tests/<package>/test_<module>.py yet, each with where it is tested today. The list
#: may only shrink: a new module comes with its test file, and a module that gets one leaves the list.
NOT_YET_MIRRORED: dict[str, str] = {
    # being rewritten this session by another stream (issue 17's s17a, s19a, s19b, s20, s21; issue 18's s18a)
    "drake_mapp/activity/fleet/assignments.py": "s20 rewrites activity/fleet; tested in fleet/test_optimiser.py",
    "drake_mapp/activity/fleet/oracle.py": "s20 rewrites activity/fleet; tested in fleet/test_bound.py",
    "drake_mapp/activity/pddl/sexpr.py": "s21 rewrites activity/pddl; tested in pddl/test_reader.py",
    "drake_mapp/activity/portfolio/in_process.py": "s17a splits the portfolio; engines/test_registry.py",
    "drake_mapp/mission/loop.py": "s17a rewrites the loop as a class; mission/test_plan.py",
    "drake_mapp/activity/pddl/names.py": "s21, merged this session; pddl/test_names_and_types.py",
    "drake_mapp/activity/pddl/types.py": "s21, merged this session; pddl/test_names_and_types.py",
    "drake_mapp/report/georef.py": "s18b, merged this session; report/test_geojson.py, report/test_qgc.py",
    # tested inside the test file of the module that drives it (to be split out)
    "drake_mapp/activity/engines/lpg.py": "engines/test_checks.py (needs up-lpg)",
    "drake_mapp/activity/model/domain.py": "model/test_problem.py",
    "drake_mapp/geometry/cover/coverage.py": "geometry/cover/test_builder.py",
    "drake_mapp/geometry/cover/shortcuts.py": "geometry/cover/test_builder.py",
    "drake_mapp/plotting/flight.py": "cli/test_commands.py (the figures of a run)",
    "drake_mapp/plotting/flight_sim.py": "cli/test_flight_commands.py",
    "drake_mapp/plotting/geometry3d.py": "geometry/test_stage.py (city_block)",
    "drake_mapp/plotting/paths.py": "cli/test_commands.py",
    "drake_mapp/plotting/schedule.py": "activity/test_schedule.py",
    "drake_mapp/report/files.py": "cli/test_commands.py",
    "drake_mapp/scenario/field_checks.py": "scenario/test_validation.py",
    "drake_mapp/scenario/schema.py": "scenario/test_validation.py",
    "drake_mapp/scenario/vehicle_checks.py": "scenario/test_validation.py",
    "drake_mapp/testing/fuzz.py": "scenario/test_fuzz.py",
    "drake_mapp/testing/mission_fuzz.py": "scenario/test_fuzz.py",
    "drake_mapp/testing/mutations.py": "scenario/test_fuzz.py",
}


def test_every_module_with_logic_has_its_test_file():
    from drake_mapp.testing.architecture import untested_modules

    untested = set(untested_modules(ROOT, "drake_mapp", ROOT / "tests"))
    new = sorted(untested - set(NOT_YET_MIRRORED))
    assert not new, "modules without tests/<package>/test_<module>.py:\n" + "\n".join(new)
    done = sorted(set(NOT_YET_MIRRORED) - untested)
    assert not done, "now mirrored (remove from NOT_YET_MIRRORED):\n" + "\n".join(done)
