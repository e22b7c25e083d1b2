"""Headless Chromium driven over the DevTools protocol (a websocket, aiohttp's client), for
tests that need the page a browser renders.

Why not ``chromium --dump-dom --virtual-time-budget``: the MLflow UI loads its charts
lazily, and whether a chart is drawn when the virtual budget runs out depends on the
machine's load (measured: drawn at a 15 s budget, not at 30 s, on the same page). Here the
page is loaded once and its DOM read every half second until what the test looks for is
there, or a real-time deadline passes.
"""

from __future__ import annotations

import asyncio
import html
import json
import re
import shutil
import signal
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

from sweep import procs

CHROMIUM = shutil.which("chromium")


class Chromium:
    """One headless Chromium with a fresh profile; stop it with :meth:`stop`."""

    def __init__(self, tmp_dir: Path):
        self.profile = Path(tempfile.mkdtemp(prefix="chromium-", dir=tmp_dir))
        self.proc = subprocess.Popen(
            [
                CHROMIUM,
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--no-first-run",
                f"--user-data-dir={self.profile}",
                "--window-size=1920,1200",
                "--remote-debugging-port=0",
                "--remote-debugging-address=127.0.0.1",
                "about:blank",
            ],  # fmt: skip
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        self.port = self._devtools_port()

    def _devtools_port(self, timeout: float = 60) -> int:
        """Chromium writes the port it bound to ``DevToolsActivePort`` in the profile."""
        path = self.profile / "DevToolsActivePort"
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"chromium exited with status {self.proc.returncode}")
            if path.exists() and path.read_text().strip():
                return int(path.read_text().split()[0])
            time.sleep(0.2)
        raise RuntimeError("chromium did not open its DevTools port")

    def page_text(self, url: str, ready, timeout: float = 90) -> str:
        """Open ``url`` and return the page's text as soon as ``ready(text)`` holds (the
        last text read if the deadline passes: the caller's asserts say what is missing)."""
        body = "document.body ? document.body.outerHTML : ''"
        return self.evaluate(url, body, lambda v: ready(as_text(v or "")), timeout, as_text)

    def evaluate(self, url: str, expression: str, ready, timeout: float = 90, then=None):
        """Open ``url`` and evaluate the JavaScript ``expression`` every half second until
        ``ready(value)`` holds; returns the value (``then(value)`` if given), the last one
        read if the deadline passes."""
        with urllib.request.urlopen(f"http://127.0.0.1:{self.port}/json/list", timeout=10) as r:
            page = next(t for t in json.load(r) if t["type"] == "page")
        value = asyncio.run(
            self._poll(page["webSocketDebuggerUrl"], url, expression, ready, timeout)
        )
        return then(value or "") if then else value

    async def _poll(self, ws_url, url, expression, ready, timeout):
        import aiohttp

        ids = iter(range(1, 1_000_000))

        async def call(ws, method, **params):
            n = next(ids)
            await ws.send_json({"id": n, "method": method, "params": params})
            while True:
                msg = await ws.receive_json(timeout=30)
                if msg.get("id") == n:
                    return msg.get("result", {})

        async with aiohttp.ClientSession() as session:
            async with session.ws_connect(ws_url, max_msg_size=0) as ws:
                await call(ws, "Page.navigate", url=url)
                value, deadline = None, time.monotonic() + timeout
                while time.monotonic() < deadline:
                    got = await call(
                        ws, "Runtime.evaluate", expression=expression, returnByValue=True
                    )
                    value = got.get("result", {}).get("value")
                    if ready(value):
                        return value
                    await asyncio.sleep(0.5)
                return value

    def stop(self) -> None:
        procs.stop_group(self.proc, signal.SIGTERM, grace=5.0)
        shutil.rmtree(self.profile, ignore_errors=True)


def as_text(markup: str) -> str:
    """Markup as its visible words: scripts and styles dropped, tags to spaces."""
    text = re.sub(r"<script.*?</script>|<style.*?</style>", " ", markup, flags=re.S)
    return html.unescape(re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", text)))
