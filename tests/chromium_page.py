"""A page open in headless Chromium, looked at over the DevTools protocol: the test
evaluates JavaScript in it as often as it likes while the page stays open, as a
person's browser would."""
import asyncio
import json
import os
import re
import shutil
import signal
import subprocess
import time
import urllib.request
from pathlib import Path

import aiohttp

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
INSTALL = "Chromium is not installed (apt install chromium; CI installs it)"


class HeadlessPage:
    """Headless Chromium with ``url`` open.

    Args:
        url: the page.
        profile: an empty folder for Chromium's profile.
        timeout_s: wall seconds to wait for Chromium to start.
    """

    def __init__(self, url: str, profile: Path, timeout_s: float = 60.0) -> None:
        profile.mkdir(parents=True, exist_ok=True)
        self.process = subprocess.Popen(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-sync",
             "--disable-background-networking", "--disable-component-update", f"--user-data-dir={profile}",
             "--remote-debugging-port=0", url], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            start_new_session=True)
        # Chromium writes the port it picked into its profile once it listens.
        active = profile / "DevToolsActivePort"
        deadline = time.monotonic() + timeout_s
        while not (active.is_file() and active.read_text().strip()):
            if time.monotonic() > deadline or self.process.poll() is not None:
                self.kill()
                raise RuntimeError(f"headless Chromium did not open its DevTools port (exit {self.process.poll()})")
            time.sleep(0.1)
        port = int(active.read_text().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as response:
            pages = [target for target in json.load(response) if target["type"] == "page"]
        self._socket = pages[0]["webSocketDebuggerUrl"]

    def evaluate(self, expression: str):
        """Returns the value of the JavaScript ``expression`` in the page (JSON-like values)."""
        result = asyncio.run(self._call("Runtime.evaluate", {"expression": expression, "returnByValue": True}))
        assert "exceptionDetails" not in result, result
        return result["result"].get("value")

    def navigate(self, url: str) -> None:
        """Opens ``url`` in the same page (``evaluate`` then sees it once it has loaded)."""
        asyncio.run(self._call("Page.navigate", {"url": url}))

    async def _call(self, method: str, params: dict) -> dict:
        async with aiohttp.ClientSession() as session:
            async with session.ws_connect(self._socket, max_msg_size=0) as socket:
                await socket.send_json({"id": 1, "method": method, "params": params})
                async for message in socket:
                    reply = json.loads(message.data)
                    if reply.get("id") == 1:
                        return reply["result"]
        raise RuntimeError("Chromium closed the DevTools connection")

    def kill(self) -> None:
        """Kills the browser and its helper processes, as a user closing it hard would."""
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass  # it had ended, helpers and all
        self.process.wait()


# What every mission report page shows (report/templates/report.html.j2).
REPORT_PARTS = ('id="verdict"', 'id="summary"', 'id="tubes-table"', 'id="topdown"', 'id="timeline-svg"',
                'id="recoveries"', 'id="tree-overview"', 'class="keyframe"')


def dump_dom(page: Path, profile: Path) -> str:
    """The file ``page`` as headless Chromium renders it, once its pictures loaded."""
    result = subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={profile}", "--virtual-time-budget=3000", "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=90)
    assert result.returncode == 0, result.stderr[-2000:]
    return result.stdout


def summary_text(dom: str) -> str:
    """The text of a report's summary section, tags stripped."""
    section = re.search(r'<section id="summary">(.*?)</section>', dom, flags=re.S).group(1)
    return re.sub(r"<[^>]+>", " ", section)
