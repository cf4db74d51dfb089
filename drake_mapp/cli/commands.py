"""The ``drake-mapp`` sub-commands: one function each, from parsed arguments to files, lines and an exit code.

Takes the ``argparse.Namespace`` of :func:`~drake_mapp.cli.parser.build_parser`; each ``command_*`` function
combines the stages (loading, planning, reporting, flying) and returns an exit code (``EXIT_OK``,
``EXIT_FAILED``, ``EXIT_BAD_INPUT``, ``EXIT_INTERRUPTED`` of :mod:`drake_mapp.cli.parser`); :data:`COMMANDS` maps
each sub-command's name to its function.
Errors of the project's own are raised to :func:`drake_mapp.cli.main`, which prints them as one line.
"""

from __future__ import annotations

import sys
from pathlib import Path

from drake_mapp.cli.parser import EXIT_BAD_INPUT, EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, batch_keys, bench_methods
from drake_mapp.progress import StageTimer

__all__ = ["COMMANDS", "default_scenario"]



def default_scenario() -> Path:
    """The bundled paper scenario (``scenarios/paper_delivery.yaml``, found by the examples registry)."""
    from drake_mapp.scenario.examples import example_path

    return example_path("paper_delivery")



def command_plan(args) -> int:
    from drake_mapp.activity.portfolio.options import portfolio_options
    from drake_mapp.exceptions import DrakeMappError
    from drake_mapp.mission import MissionOptions, plan_mission
    from drake_mapp.report.figures import FiguresAhead
    from drake_mapp.report.files import prepare_output, remove_mission_files, write_geometry_files, write_mission_files
    from drake_mapp.scenario import load_scenario

    scenario = load_scenario(args.scenario or default_scenario())
    if args.radius is not None:
        scenario = _with_radius(scenario, args.radius)
    out = prepare_output(args.out or Path("out") / scenario.name)
    planner = portfolio_options(args.planner, time_budget_s=args.planner_time)
    options = MissionOptions(method=args.method, planner=planner, max_iterations=args.max_iterations)
    if args.separation_rounds is not None:
        from dataclasses import replace

        options = replace(options, separation=replace(options.separation, planner_rounds=args.separation_rounds))
    if args.rest_to_rest:
        if args.method != "bezier":
            print(f"error: --rest-to-rest needs --method bezier (the {args.method} paths have free end velocities)",
                  file=sys.stderr)
            return EXIT_BAD_INPUT
        from dataclasses import replace

        options = replace(options, bezier=replace(options.bezier, rest_at_ends=2, degree=5))
    print(f"drake-mapp plan: {scenario.name} ({scenario.source}), method {args.method}", flush=True)
    with FiguresAhead(out, scenario) as figures:  # a helper process draws the figures meanwhile, on a second core
        try:
            plan = plan_mission(scenario, options=options, on_geometry=figures.geometry_known)
        except (DrakeMappError, KeyboardInterrupt) as error:
            partial = getattr(error, "partial", None)
            if partial:
                remove_mission_files(out)
                written = write_geometry_files(out, partial, ahead=figures)
                print(f"partial results written to {out}/ ({len(written)} files)", file=sys.stderr)
            raise
        from drake_mapp.flight.setpoints import SetpointOptions
        from drake_mapp.report.georef import MapExportOptions

        setpoints = SetpointOptions(rate_hz=args.setpoint_rate, frame=args.frame)
        exports = MapExportOptions(chord_tolerance=args.chord_tolerance)
        with StageTimer().timing("files and figures"):  # the CLI's own stages go the stages' progress path
            written = write_mission_files(plan, out, setpoints=setpoints, exports=exports, ahead=figures)
    _print_limits(plan)
    for iteration in plan.iterations:
        if not iteration.violations and not iteration.replanned_pairs:
            state = "holds"
        elif iteration.violations:
            state = (f"{len(iteration.violations)} violation(s) when flown ({iteration.violations[0]}); replanned "
                     f"with {len(iteration.replanned_pairs)} smooth length(s)")
        else:
            state = f"holds, but {len(iteration.replanned_pairs)} smooth length(s) differ: replanned with them"
        print(f"  round {iteration.index + 1}: planned makespan {iteration.makespan:.2f} s "
              f"({iteration.planner}), flown {iteration.flown_makespan:.2f} s: {state}")
    print(f"wrote {len(written)} files to {out}/")
    flown_ok = True
    if args.simulate or args.animate:
        from drake_mapp.flight.timeline import mission_flights

        flown_ok = _fly(scenario, mission_flights(plan), out, simulate=args.simulate, animate=args.animate)
    if not plan.ok:
        print(f"error: the plan is not consistent after {len(plan.iterations)} rounds: {plan.inconsistency}",
              file=sys.stderr)
        return EXIT_FAILED
    print(f"consistent plan: makespan {plan.makespan:.2f} s, {len(plan.paths)} smooth paths, "
          f"lowest battery {min(e for trace in plan.replay.energy.values() for _, e in trace):.2f}; "
          f"{plan.flown_note}")
    separation = plan.separation
    if separation is not None and separation.closest is not None:
        closest = separation.closest
        print(f"separation {closest.required:.3g}: closest approach in the air {closest.distance:.3f} "
              f"({closest.first_vehicle}, {closest.second_vehicle} at t={closest.time_s:.2f} s); "
              f"{len(separation.conflicts)} conflict(s) resolved by {len(separation.waits)} wait(s) on the "
              f"ground, makespan +{separation.makespan_cost_s:.2f} s")
    rounds = plan.separation_rounds
    if rounds is not None:
        aware = rounds.planner_aware_makespan_s
        print(f"separation resolved {rounds.winner}: makespan {rounds.post_hoc_makespan_s:.2f} s with post-hoc "
              f"waits, {'-' if aware is None else f'{aware:.2f}'} s planned around "
              f"{len(rounds.exclusions)} flight exclusion(s)")
    if plan.paths:
        body = plan.scenario.body_radius
        print(f"clearance of the flown paths from the obstacles: {min(p.quality.clearance for p in plan.paths):.3f} "
              f"(body radius + clearance {body:g}); geometry: {plan.geometry_note}")
    return EXIT_OK if flown_ok else EXIT_FAILED


def _fly(scenario, flights, out: Path, *, simulate: bool, animate: bool, simulation_options=None) -> bool:
    """Simulate (with ``simulation_options``, a SimulationOptions; None: the defaults) and/or animate the
    flights, write their files, print a line per flight; False if one failed."""
    from drake_mapp.flight.animation import animate_mission
    from drake_mapp.flight.simulation import SimulationOptions, simulate_mission
    from drake_mapp.report.files import write_simulation_files

    tracks, ok = None, True
    if simulate:
        with StageTimer().timing("simulation (Drake)"):
            simulation = simulate_mission(scenario, flights, options=simulation_options or SimulationOptions())
        written = write_simulation_files(simulation, scenario, out)
        for f in simulation.flights:
            print(f"  flight {f.schedule_index:>2d} {f.vehicle} {f.origin}->{f.destination}: {f.status.value:<9s} "
                  f"tracking error max {f.max_error_m:.4f} m, RMS {f.rms_error_m:.4f} m; clearance "
                  f"{f.clearance_m:.4f} m (planned {f.planned_clearance_m:.4f}, radius {f.radius_m:g}); "
                  f"tilt <= {f.max_tilt_deg:.1f} deg")
        print(f"simulation: {simulation.status.value}; wrote {', '.join(str(p.relative_to(out)) for p in written)}")
        tracks = {name: v.track for name, v in simulation.vehicles.items()}
        if not simulation.ok:
            bad = next(f for f in simulation.flights if not f.status.ok)
            print(f"error: simulation: flight {bad.schedule_index} ({bad.origin}->{bad.destination}) is "
                  f"{bad.status.value}: clearance {bad.clearance_m:.4f} m against a radius of {bad.radius_m:g} m, "
                  f"tracking error up to {bad.max_error_m:.4f} m; a vehicle radius (inflated obstacles) or a "
                  "slower flight would help", file=sys.stderr)
            ok = False
    if animate:
        with StageTimer().timing("animation (Meshcat)"):
            animation = animate_mission(scenario, flights, tracks=tracks)
            path = animation.save(out / "mission.html")
        print(f"animation: {path} ({animation.frames} frames, {animation.playback_duration_s:.0f} s of playback "
              f"for {animation.mission_duration_s:.0f} s of mission)")
    return ok


def _print_limits(plan) -> None:
    """Each limited flight's slow-down and the peak of every limit against its bound (issue 11)."""
    for flown in plan.paths:
        if flown.limits is None:
            continue
        k = plan.slowdowns.get((flown.origin, flown.destination), 1.0)
        state = "held" if flown.limits.ok else "BROKEN"
        print(f"  limits {flown.vehicle} {flown.origin}->{flown.destination} ({flown.smooth.total_duration_s:.1f} s, "
              f"slowed {k:.3g} x): {state}: {flown.limits.describe()}")
    quadrotor_flights = [f for f in plan.paths if plan.scenario.vehicle(f.vehicle).model == "quadrotor"]
    end_speeds = [float((f.smooth.trajectory.EvalDerivative(t, 1) ** 2).sum() ** 0.5) for f in quadrotor_flights
                  for t in (f.smooth.trajectory.start_time(), f.smooth.trajectory.end_time())]
    if end_speeds and max(end_speeds) > 1e-6:
        print(f"  note: quadrotor flights start or end at up to {max(end_speeds):.3g} m/s, so the setpoints jump from "
              "and to the hovers; --rest-to-rest makes every flight start and stop at rest")


def _with_radius(scenario, radius: float):
    """The scenario with every vehicle's radius set to ``radius``, validated again (regions of interest too
    small for the body are a scenario error)."""
    from drake_mapp.scenario import scenario_from_dict, scenario_to_dict

    data = scenario_to_dict(scenario)
    for vehicle in data["vehicles"]:
        vehicle["radius"] = radius
    return scenario_from_dict(data, source=f"{scenario.source} with --radius {radius:g}")


def command_bench(args) -> int:
    from drake_mapp.bench.paths import markdown_report, print_row, run_path_benchmark, write_path_benchmark
    from drake_mapp.environment import machine_description

    scenario = args.scenario or default_scenario()
    methods = args.methods or bench_methods()
    rows = run_path_benchmark(scenario, methods=methods, repeats=args.repeats, time_limit_s=args.time_limit,
                              progress=print_row)
    report = markdown_report(rows, scenario_path=str(scenario), repeats=args.repeats, time_limit_s=args.time_limit,
                             machine=machine_description())
    print(report)
    if args.out:
        for path in write_path_benchmark(rows, report, args.out):
            print(f"wrote {path}")
    return EXIT_OK


def command_solve_pddl(args) -> int:
    from drake_mapp.activity.engines.catalogue import PDDL_ENGINES, engine_spec
    from drake_mapp.activity.engines.checks import val_verdict
    from drake_mapp.activity.pddl.reader import PddlInputError, read_pddl
    from drake_mapp.activity.portfolio.options import portfolio_options
    from drake_mapp.activity.portfolio.supervisor import solve_pddl
    from drake_mapp.activity.schedule import plan_text
    from drake_mapp.report.files import prepare_output

    options = portfolio_options(args.planner or PDDL_ENGINES, time_budget_s=args.time)
    for path in (args.domain, args.problem):
        if not path.is_file():
            print(f"error: {path}: no such file; give a PDDL domain and a PDDL problem", file=sys.stderr)
            return EXIT_BAD_INPUT
    if args.out:
        prepare_output(args.out.parent)
    try:
        pddl = read_pddl(args.domain, args.problem)
    except PddlInputError as error:
        print(f"error: {args.domain} / {args.problem}: not a PDDL pair that can be read: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(f"read: {pddl.route} (UP's PDDL reader{' after equivalent rewrites' if pddl.rewrites else ''})")
    for note in pddl.rewrites:
        print(f"  rewrite: {note}")
    if pddl.planning_variant is not None:
        print("  engines plan on a variant that reads ?duration at the end; a plan counts once valid on the rewrite")
    if any(engine_spec(n).grounded for n in options.engines) and pddl.grounded[0] is not None:
        print(f"  {pddl.grounded[1]}: {', '.join(n for n in options.engines if engine_spec(n).grounded)} "
              "plan on it, their plans mapped back to the actions read")
    result = solve_pddl(args.domain, args.problem, options=options, pddl=pddl)
    for report in result.reports:
        makespan = "-" if report.makespan is None else f"{report.makespan:.3f}"
        print(f"  {report.engine:<12s} {report.status:<12s} {report.time_s:8.2f} s  makespan {makespan}"
              + (f"  ({' '.join(report.message.split())[:160]})" if report.message else ""))
    if not result.ok:
        print(f"error: no engine found a valid plan ({result.status})", file=sys.stderr)
        return EXIT_FAILED
    text = plan_text(result.schedule)
    print(f"best: {result.engine}, makespan {result.makespan:.3f} s")
    verdict = val_verdict(args.domain, args.problem, result.schedule)
    if verdict is None:
        print("VAL: Validate is not on PATH (https://github.com/KCL-Planning/VAL); UP's validator's verdict stands")
    else:
        print(f"VAL: {'valid' if verdict[0] else 'INVALID'}: {verdict[1]}")
    print(text)
    if args.out:
        args.out.write_text(text, encoding="utf-8")
    return EXIT_OK


def command_batch(args) -> int:
    from drake_mapp.batch import BatchOptions, run_batch

    grid: dict[str, list[str]] = {}
    for item in args.grid:
        key, sep, values = item.partition("=")
        if not sep or not values:
            print(f"error: --grid {item}: write KEY=V1,V2 (keys: {batch_keys()})", file=sys.stderr)
            return EXIT_BAD_INPUT
        grid.setdefault(key.strip().replace("-", "_"), []).extend(v.strip() for v in values.split(","))
    options = BatchOptions(out=args.out, scheduler=args.scheduler, workers=args.workers, timeout_s=args.timeout,
                           retry_failed=args.retry_failed, progress=not args.no_progress)
    try:
        result = run_batch(args.sources, grid, options=options)
    except (ValueError, ImportError) as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    counts: dict[str, int] = {}
    for row in result.rows:
        counts[row["status"]] = counts.get(row["status"], 0) + 1
    print(f"{len(result.rows)} runs ({result.ran} now, {result.skipped} already recorded) in {result.wall_s:.1f} s: "
          + ", ".join(f"{n} {status}" for status, n in sorted(counts.items())))
    print("wrote " + ", ".join(str(path) for path in result.files))
    if not result.ok:
        print("interrupted: the finished runs are written; run the same command again to do the rest",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_OK


def command_check(args) -> int:
    from drake_mapp.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    print(f"{scenario.source}: valid scenario {scenario.name!r}: {scenario.dimension}D, "
          f"{len(scenario.obstacles)} obstacles, {len(scenario.regions_of_interest)} regions of interest, "
          f"{len(scenario.vehicles)} vehicle(s), {len(scenario.packages)} package(s)")
    if scenario.footprints:
        shown = "" if scenario.map is None else (
            f" from {scenario.map.buildings} buildings ({scenario.map.flown_over} flown over), origin lon/lat "
            f"{list(scenario.map.origin)}, lengths in metres")
        print(f"  {len(scenario.footprints)} footprints as {len(scenario.obstacles)} convex pieces{shown}")
    for vehicle in scenario.vehicles:
        if vehicle.model != "point" or vehicle.limits.given():
            limits = ", ".join(f"{k} {v:g}" for k, v in vehicle.limits.given().items()) or "no limits"
            print(f"  {vehicle.name}: {vehicle.model}, cruise {vehicle.speed:g} m/s; {limits}")
    return EXIT_OK


def command_simulate(args) -> int:
    from drake_mapp.flight.simulation import SimulationOptions
    from drake_mapp.report.files import prepare_output, read_plan_file
    from drake_mapp.scenario import load_scenario

    scenario, flights = read_plan_file(args.plan_dir, load_scenario(args.scenario) if args.scenario else None)
    out = prepare_output(args.out or (args.plan_dir if args.plan_dir.is_dir() else args.plan_dir.parent))
    rate = SimulationOptions().control_rate_hz if args.control_rate is None else args.control_rate
    print(f"drake-mapp simulate: {scenario.name}, {len(flights)} flight(s), controller at {rate:g} Hz", flush=True)
    options = SimulationOptions(control_rate_hz=rate, radius=args.radius)
    ok = _fly(scenario, flights, out, simulate=True, animate=args.animate, simulation_options=options)
    return EXIT_OK if ok else EXIT_FAILED


COMMANDS = {"plan": command_plan, "bench": command_bench, "solve-pddl": command_solve_pddl,
            "check": command_check, "batch": command_batch, "simulate": command_simulate}

