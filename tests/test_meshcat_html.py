"""One Meshcat page playing several recordings in turn (``sweep.meshcat_html``), on pages
written by Drake's own ``Meshcat.StaticHtml()``, and played by a real headless Chromium."""

from __future__ import annotations

import numpy as np
import pytest

from sweep.meshcat_html import aim_camera, commands, play_in_turn


def _page(heights, path="/drake/box", fps=64.0, first=0, extra=None) -> str:
    """A real StaticHtml page: one box, recorded rising through ``heights`` (a frame each,
    from frame ``first``); ``extra``: the path of a second, static box."""
    from pydrake.geometry import Box, Meshcat, MeshcatAnimation
    from pydrake.math import RigidTransform

    meshcat = Meshcat()
    meshcat.SetObject(path, Box(0.1, 0.1, 0.1))
    if extra is not None:
        meshcat.SetObject(extra, Box(0.1, 0.1, 0.1))
    animation = MeshcatAnimation(frames_per_second=fps)
    for frame, z in enumerate(heights, start=first):
        animation.SetTransform(frame, path, RigidTransform([0.0, 0.0, z]))
    meshcat.SetAnimation(animation)
    return meshcat.StaticHtml()


def _recording(page: str) -> dict:
    (animation,) = [c for c in commands(page) if c["type"] == "set_animation"]
    return animation


def _track(page: str, name: str) -> list[dict]:
    (clip,) = [a["clip"] for a in _recording(page)["animations"]]
    return next(t for t in clip["tracks"] if t["name"] == name)["keys"]


def test_each_recording_plays_after_the_last_one_ended_and_a_held_pause():
    first, second = _page([0.0, 0.1, 0.2]), _page([1.0, 1.1, 1.2, 1.3, 1.4])
    page, windows = play_in_turn([first, second], pause_s=0.5)
    assert windows == [(0.0, 2 / 64), ((2 + 32 + 1) / 64, (2 + 32 + 1 + 4) / 64)]
    keys = _track(page, ".position")
    times = [k["time"] for k in keys]
    assert times == [0, 1, 2, 34, 35, 36, 37, 38, 39, 71]  # 32 frames of pause after each
    z = [k["value"][2] for k in keys]
    np.testing.assert_allclose(z, [0, 0.1, 0.2, 0.2, 1.0, 1.1, 1.2, 1.3, 1.4, 1.4])
    # the scene (the box) and everything but the recording are the first page's
    rest = [c for c in commands(page) if c["type"] != "set_animation"]
    assert rest == [c for c in commands(first) if c["type"] != "set_animation"]
    assert len(page) < len(first) + len(second) / 2  # one copy of Meshcat's bundle


def test_a_part_whose_recording_starts_late_holds_its_first_pose_from_its_start():
    page, windows = play_in_turn([_page([0.0, 0.1]), _page([1.0, 1.1], first=3)], pause_s=0.0)
    keys = _track(page, ".position")
    # part 2 starts at frame 2 and holds z = 1.0 until its first key, no blend from 0.1
    assert [(k["time"], k["value"][2]) for k in keys][2:4] == [(2, 1.0), (5, 1.0)]
    assert windows[1] == (2 / 64, (2 + 4) / 64)


def test_pages_of_different_scenes_or_rates_are_refused():
    with pytest.raises(ValueError, match="page 1: its scene or frame rate differs"):
        play_in_turn([_page([0.0, 1.0]), _page([0.0, 1.0], path="/drake/other")])
    with pytest.raises(ValueError, match="page 1: its scene or frame rate differs"):
        play_in_turn([_page([0.0, 1.0]), _page([0.0, 1.0], fps=30.0)])
    with pytest.raises(ValueError, match="page 1: its scene or frame rate differs"):
        play_in_turn([_page([0.0, 1.0]), _page([0.0, 1.0], extra="/drake/static")])
    with pytest.raises(ValueError, match="at least one page"):
        play_in_turn([])


def test_chromium_plays_the_joined_page_for_as_long_as_its_parts(tmp_path):
    from tests.headless_chromium import CHROMIUM, Chromium

    if CHROMIUM is None:
        pytest.skip("needs Debian's chromium")
    page, windows = play_in_turn([_page(np.linspace(0, 1, 65)), _page(np.linspace(1, 0, 129))])
    path = tmp_path / "joined.html"
    path.write_text(page)
    browser = Chromium(tmp_path)
    try:
        duration = browser.evaluate(
            path.as_uri(),
            "(typeof viewer !== 'undefined' && viewer.animator) ? viewer.animator.duration : 0",
            lambda v: bool(v),
            timeout=60,
        )
    finally:
        browser.stop()
    # Meshcat's animator runs to the last key: the second part's end plus its held pause
    assert duration == pytest.approx(windows[-1][1] + 1.0)
    assert windows == [(0.0, 1.0), (2.015625, 4.015625)]


def _side_view_page(box_at) -> str:
    """A StaticHtml page in Figure 6's 2-D mode (``sweep.figure6``'s view: a camera 3 m in
    front of (0.2, 0, 0.9), looking along +y, 2 m high) and one box at ``box_at``."""
    from pydrake.geometry import Box, Meshcat
    from pydrake.math import RigidTransform

    from sweep.figure6 import VIEW_BOUNDS, VIEW_CENTRE

    x, y, z = VIEW_CENTRE
    meshcat = Meshcat()
    meshcat.Set2dRenderMode(RigidTransform([x, y - 3.0, z]), **VIEW_BOUNDS)
    meshcat.SetObject("/drake/box", Box(0.1, 0.1, 0.1))
    meshcat.SetTransform("/drake/box", RigidTransform(list(box_at)))
    return meshcat.StaticHtml()


def test_aim_camera_adds_the_target_in_meshcats_y_up_frame_after_the_scene():
    page = _side_view_page((0.2, 0.0, 1.7))
    aimed = aim_camera(page, (0.2, 0.5, 0.9))
    assert commands(aimed)[:-1] == commands(page)
    assert commands(aimed)[-1] == {"type": "set_target", "value": [0.2, 0.9, -0.5]}
    with pytest.raises(ValueError, match="not a Meshcat StaticHtml page"):
        aim_camera("<html></html>", (0, 0, 0))


# Where the box lands on the screen: normalised device coordinates, -1..1 on each axis.
_BOX_ON_SCREEN = """(() => {
  if (typeof viewer === 'undefined' || !viewer.scene_tree) return null;
  const drake = viewer.scene_tree.children['drake'];
  if (!drake || !drake.children['box'] || viewer.controls.target.lengthSq() === 0) return null;
  viewer.controls.update();  // what each rendered frame does first
  viewer.scene.updateMatrixWorld(true);
  const v = new MeshCat.THREE.Vector3();
  drake.children['box'].object.getWorldPosition(v);
  v.project(viewer.camera);
  return [v.x, v.y];
})()"""


def test_chromium_shows_a_point_near_the_top_of_the_aimed_view_where_it_belongs(tmp_path):
    """Figure 6's view spans z 0.9 +- 1 m, so a point at z = 1.7 m (the head) is drawn at
    0.8 of the half height above the middle. Without ``aim_camera`` the camera faces the
    origin and that point is off the top of the screen."""
    from tests.headless_chromium import CHROMIUM, Chromium

    if CHROMIUM is None:
        pytest.skip("needs Debian's chromium")
    path = tmp_path / "aimed.html"
    path.write_text(aim_camera(_side_view_page((0.2, 0.0, 1.7)), (0.2, 0.0, 0.9)))
    browser = Chromium(tmp_path)
    try:
        where = browser.evaluate(path.as_uri(), _BOX_ON_SCREEN, lambda v: v is not None, 60)
    finally:
        browser.stop()
    assert where is not None, "the page never showed the box with its camera aimed"
    x, y = where
    assert y == pytest.approx(0.8, abs=0.02)
    assert -1 < x < 1
