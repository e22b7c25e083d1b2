"""Several Meshcat recordings of one scene played one after the other, in one HTML file.

``Meshcat.StaticHtml()`` writes a self-contained page: Meshcat's JavaScript bundle (about
2.2 MB) followed by the scene as a list of msgpack commands, each embedded as
``fetch("data:application/octet-binary;base64,...")``, the last of them the recording
(``set_animation``: per scene path, tracks of keys ``{time: frame, value}`` at ``fps``).
The recording itself is some 60 kB. Figure 6 draws four pushes of the same robot, so one
page per push stored the bundle four times: 9 of the committed store's 47 MB.

:func:`play_in_turn` keeps the first page's scene and bundle and replaces its recording
by all of them in turn, each shifted to start after the previous one ended plus a pause
that holds its last pose. Decision: the pages must show the same scene (the same objects,
the same animated paths and tracks, the same ``fps``), which is what ``sweep.figure6``
gives it (the same plant, one page per push); anything else raises ``ValueError`` rather
than playing a wrong picture. Only the first page's static commands are kept (the
others' differ only in the poses they were left at, which the recording overrides).
MLflow's artifact view shows HTML in a sandboxed frame, so the page must stay
self-contained: a shared script file would not load there.

:func:`aim_camera` adds what ``StaticHtml`` leaves out: the camera's target. Meshcat's
orbit controls turn the camera to face its target on every frame, and the target is the
world origin unless a ``set_target`` command says otherwise; Drake's
``Meshcat.SetCameraTarget`` sends one to a live browser but ``StaticHtml`` does not record
it. So a page recorded after ``Set2dRenderMode`` with the camera raised to the body's middle
looked at the foot instead: the upper half of the 4-link robot was cut off (measured in
headless Chromium; ``tests/test_meshcat_html.py`` projects a point of the scene).
"""

from __future__ import annotations

import base64
import re

import msgpack

_COMMAND = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]*)"\)')


def _decode(match: re.Match) -> dict:
    return msgpack.unpackb(base64.b64decode(match.group(1)), raw=False, strict_map_key=False)


def commands(html: str) -> list[dict]:
    """The scene commands embedded in a ``StaticHtml`` page, in order."""
    return [_decode(m) for m in _COMMAND.finditer(html)]


def _script(command: dict) -> str:
    """One command as the page's own kind of statement (a ``data:`` fetch, then handled)."""
    data = base64.b64encode(msgpack.packb(command, use_bin_type=True)).decode()
    return (
        f'\nfetch("data:application/octet-binary;base64,{data}")\n'
        "    .then(res => res.arrayBuffer())\n"
        "    .then(buffer => viewer.handle_command_bytearray(new Uint8Array(buffer)));\n"
    )


def aim_camera(html: str, target_in_world) -> str:
    """The page with its camera turned to ``target_in_world`` (x, y, z; Drake's z up).

    Meshcat's three.js scene has y up, so the target is sent as (x, z, -y), as Drake's
    ``SetCameraTarget`` does. The command goes after the page's last one.
    """
    x, y, z = (float(v) for v in target_in_world)
    found = list(_COMMAND.finditer(html))
    if not found:
        raise ValueError("aim_camera: not a Meshcat StaticHtml page (no scene commands)")
    end = html.index(";", found[-1].end()) + 1  # the end of the last command's statement
    return html[:end] + _script({"type": "set_target", "value": [x, z, -y]}) + html[end:]


def _animation(html: str, name: str) -> tuple[re.Match, dict]:
    found = [
        (m, msg) for m in _COMMAND.finditer(html) if (msg := _decode(m))["type"] == "set_animation"
    ]
    if len(found) != 1:
        raise ValueError(f"{name}: expected one Meshcat recording, found {len(found)}")
    return found[0]


def _last_frame(animation: dict) -> float:
    tracks = [t for a in animation["animations"] for t in a["clip"]["tracks"]]
    return max((k["time"] for t in tracks for k in t["keys"]), default=0)


def _objects(html: str) -> set[str]:
    return {c["path"] for c in commands(html) if c["type"] == "set_object"}


def _keys(anim: dict) -> dict[tuple[str, str], list[dict]]:
    return {
        (a["path"], t["name"]): t["keys"] for a in anim["animations"] for t in a["clip"]["tracks"]
    }


def play_in_turn(pages: list[str], pause_s: float = 1.0) -> tuple[str, list[tuple[float, float]]]:
    """One page playing the recordings of ``pages`` one after the other.

    Returns the page and, per input page, the (start, end) of its part in seconds.
    """
    if not pages:
        raise ValueError("play_in_turn needs at least one page")
    first_match, merged = _animation(pages[0], "page 0")
    rates = {a["clip"]["fps"] for a in merged["animations"]}
    if len(rates) > 1:
        raise ValueError(f"page 0: tracks at several frame rates {sorted(rates)}")
    fps = rates.pop() if rates else 30.0
    joined = {key: [] for key in _keys(merged)}
    objects = _objects(pages[0])
    hold = round(pause_s * fps)  # whole frames, as Meshcat's own keys
    windows, offset = [], 0
    for index, page in enumerate(pages):
        _, anim = _animation(page, f"page {index}")
        keys = _keys(anim)
        same_objects = index == 0 or _objects(page) == objects
        rate = {a["clip"]["fps"] for a in anim["animations"]} - {fps}
        if set(keys) != set(joined) or rate or not same_objects:
            raise ValueError(f"page {index}: its scene or frame rate differs from page 0's")
        end = _last_frame(anim)
        for key, track in keys.items():
            shifted = [{**k, "time": k["time"] + offset} for k in track]
            if shifted and shifted[0]["time"] > offset:  # no blend from the previous part
                shifted.insert(0, {**shifted[0], "time": offset})
            if shifted and hold:  # hold the last pose through the pause
                shifted.append({**shifted[-1], "time": offset + end + hold})
            joined[key] += shifted
        windows.append((offset / fps, (offset + end) / fps))
        offset += end + hold + 1
    for a in merged["animations"]:
        for t in a["clip"]["tracks"]:
            t["keys"] = joined[(a["path"], t["name"])]
    data = base64.b64encode(msgpack.packb(merged, use_bin_type=True)).decode()
    start, stop = first_match.span(1)
    return pages[0][:start] + data + pages[0][stop:], windows
