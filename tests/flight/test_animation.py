"""The Meshcat animation: the scene it records, and the saved page opened in a real headless Chromium."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

from drake_mapp.flight.animation import AnimationOptions, animate_mission
from drake_mapp.flight.timeline import MissionFlight, Track, vehicle_timelines
from drake_mapp.testing.builders import two_rooms
from drake_mapp.trajectory.common import BezierSegment, segments_to_trajectory

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def _flights():
    """Two hand-made flights of quad0 through the door of the two-room map, with a 5 s wait between them."""
    out = BezierSegment(4.0, np.array([[1.5, 1.5], [3.0, 2.5], [5.0, 2.5], [7.0, 2.5], [8.5, 3.5]]))
    back = BezierSegment(4.0, out.control_points[::-1].copy())
    return (MissionFlight(0, "quad0", "depot", "shop", 0.0, segments_to_trajectory([out])),
            MissionFlight(2, "quad0", "shop", "depot", 9.0, segments_to_trajectory([back])))


def test_timeline_hovers_between_flights_at_the_flight_altitude():
    timeline = vehicle_timelines(_flights(), two_rooms(), altitude=1.5)["quad0"]
    np.testing.assert_allclose(timeline.reference(6.0, 0)[0], [8.5, 3.5, 1.5])  # waiting at the shop
    position, velocity = timeline.reference(6.0, 1)
    np.testing.assert_allclose(velocity, 0.0)
    np.testing.assert_allclose(timeline.reference(11.0, 0)[0][:2],
                               _flights()[1].trajectory.value(2.0).ravel())  # half-way back
    np.testing.assert_allclose(timeline.reference(30.0, 0)[0], [1.5, 1.5, 1.5])  # home after the mission


def test_animation_draws_every_obstacle_region_path_and_vehicle(tmp_path):
    scenario = two_rooms()
    track = Track(np.array([0.0, 17.0]), np.array([[1.5, 1.5, 1.0], [1.5, 1.5, 1.0]]), np.zeros((2, 3)))
    animation = animate_mission(scenario, _flights(), tracks={"quad0": track},
                                options=AnimationOptions(speedup=2.0, frames_per_second=10.0))
    assert animation.status == "recorded"
    assert animation.mission_duration_s == pytest.approx(13.0)
    assert animation.frames == int(np.ceil(13.0 / 2.0 * 10.0)) + 1
    expected = ({f"/obstacles/{o.name}" for o in scenario.obstacles}
                | {f"/regions_of_interest/{r.name}" for r in scenario.regions_of_interest}
                | {"/paths/planned/quad0/flight0", "/paths/planned/quad0/flight2", "/paths/simulated/quad0",
                   "/vehicles/quad0"})
    assert expected <= set(animation.scene_paths)
    saved = animation.save(tmp_path / "mission.html")
    assert saved.read_text(encoding="utf-8").lstrip().lower().startswith("<!doctype html>")


def test_animation_options_refuse_nonsense():
    with pytest.raises(ValueError, match="speedup"):
        AnimationOptions(speedup=0.0)
    with pytest.raises(ValueError, match="altitude"):
        AnimationOptions(altitude=-1.0)


def _chromium(page, profile, *arguments) -> subprocess.Popen:
    """Headless Chromium opening ``page``, started and not waited for (``.communicate()`` waits)."""
    command = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
               "--no-first-run", "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}",
               "--virtual-time-budget=4000", "--window-size=640,480", *arguments, page.as_uri()]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)


@pytest.mark.skipif(CHROMIUM is None, reason="needs Chromium (Debian package 'chromium'; .ci/run installs it)")
def test_mission_html_draws_the_scene_in_headless_chromium(tmp_path):
    from pydrake.geometry import Meshcat

    scenario = two_rooms()
    page = animate_mission(scenario, _flights(), options=AnimationOptions(speedup=2.0)).save(
        tmp_path / "mission.html")
    source = page.read_text(encoding="utf-8")
    # the control: an empty Meshcat page, drawn by a second browser at the same time
    empty = Meshcat()
    control = tmp_path / "empty.html"
    control.write_text(empty.StaticHtml(), encoding="utf-8")
    del empty
    shots = {"scene": tmp_path / "scene.png", "empty": tmp_path / "empty.png"}
    scene_browser = _chromium(page, tmp_path / "profile_scene", f"--screenshot={shots['scene']}", "--dump-dom")
    empty_browser = _chromium(control, tmp_path / "profile_empty", f"--screenshot={shots['empty']}")
    try:
        dom = scene_browser.communicate(timeout=180)[0]
        empty_browser.communicate(timeout=180)
    finally:
        for browser in (scene_browser, empty_browser):
            browser.kill()

    # The scene tree Meshcat's page builds from the recorded commands: its control panel lists every object.
    for name in ["obstacles", "regions_of_interest", "vehicles", "paths",
                 *(o.name for o in scenario.obstacles), *(r.name for r in scenario.regions_of_interest)]:
        title = f'<li class="title">{name}</li>'
        assert title not in source  # so only the page's own JavaScript can have put it there
        assert title in dom, f"the page did not build {name!r} in its scene tree"

    # And it drew them: against a screenshot of the empty Meshcat page, many pixels differ, and the planned
    # path (and the depot) put blue where the empty page has next to none.
    import matplotlib.image

    scene, blank = ((matplotlib.image.imread(shots[n])[..., :3] * 255).astype(int) for n in ("scene", "empty"))
    changed = (np.abs(scene - blank).sum(axis=2) > 60).mean()
    assert changed > 0.05, f"only {changed:.1%} of the screenshot differs from an empty Meshcat page"

    def blue(pixels):
        return int(((pixels[..., 2] > pixels[..., 0] + 80) & (pixels[..., 2] > pixels[..., 1] + 60)).sum())

    assert blue(scene) > 3 * blue(blank) + 100, f"no planned path drawn: {blue(scene)} blue pixels"
