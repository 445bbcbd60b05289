"""The live view's web server (aiohttp), on a thread and an event loop of its own.

The tree never waits for it: the mission host puts snapshots into a ``LatestValue``
slot, and this server only reads the newest one. Routes:

- ``/``: the page (``static/index.html`` and ``static/live.js``);
- ``/events``: server-sent events, one message with the state whenever a new
  snapshot arrived, at most every ``PUSH_PERIOD_S``;
- ``/state.json``: the same state, for scripts;
- ``/camera.jpg``: the newest camera frame with perception's findings drawn.

The state JSON and the camera JPEG are made once per snapshot and frame, whatever
the number of pages open.
"""
from __future__ import annotations

import asyncio
import threading
from pathlib import Path
from typing import Optional

import cv2
from aiohttp import web

from bt_executor.common.latest_value import LatestValue
from bt_executor.trees.live_snapshot import LiveSnapshot, camera_picture

# Wall seconds between two pushes to a page: 2.5 updates a second, over the two a
# person needs to follow the tree; each costs a JSON of the whole tree here and a
# redraw in the browser, which on the robot's laptop shares the cores with the tree.
PUSH_PERIOD_S = 0.4
# Wall seconds start() waits for the server to listen.
_START_TIMEOUT_S = 10.0
_STATIC = Path(__file__).resolve().parent / "static"
_JPEG_QUALITY = 85


class LiveServer:
    """Serves the live view of the snapshots put into ``slot``.

    Args:
        slot: where the mission host puts its snapshots.
        host: the address to listen on.
        port: the port (0: any free one; ``url`` then says which).
    """

    def __init__(self, *, slot: LatestValue[LiveSnapshot], host: str, port: int) -> None:
        self.slot = slot
        self.host = host
        self.port = port
        self.url: Optional[str] = None
        self._thread: Optional[threading.Thread] = None
        self._loop: Optional[asyncio.AbstractEventLoop] = None
        self._closing: Optional[asyncio.Event] = None
        self._ready = threading.Event()
        self._error: Optional[OSError] = None
        self._state: tuple[int, bytes] = (-1, b"")
        self._streams = 0
        self._camera: tuple[Optional[tuple[float, Optional[float]]], bytes] = (None, b"")

    def start(self) -> str:
        """Starts listening; returns the page's address.

        Raises:
            OSError: the address cannot be listened on (in use, not this computer's).
        """
        self._thread = threading.Thread(target=self._run, name="live view server", daemon=True)
        self._thread.start()
        if not self._ready.wait(_START_TIMEOUT_S):
            raise OSError(f"the live view did not start listening on {self.host}:{self.port} "
                          f"within {_START_TIMEOUT_S:g} s")
        if self._error is not None:
            raise OSError(f"cannot serve the live view on {self.host}:{self.port}: {self._error.strerror or self._error}")
        return self.url

    @property
    def open_streams(self) -> int:
        """How many pages are reading the events now."""
        return self._streams

    def stop(self) -> None:
        """Closes every page's stream and stops the server."""
        if self._loop is not None and self._closing is not None and self._thread is not None:
            self._loop.call_soon_threadsafe(self._closing.set)
            self._thread.join(timeout=_START_TIMEOUT_S)

    def _run(self) -> None:
        self._loop = asyncio.new_event_loop()
        try:
            self._loop.run_until_complete(self._serve())
        finally:
            self._loop.close()

    async def _serve(self) -> None:
        self._closing = asyncio.Event()
        app = web.Application()
        app.router.add_get("/", self._page)
        app.router.add_get("/live.js", self._script)
        app.router.add_get("/events", self._events)
        app.router.add_get("/state.json", self._state_json)
        app.router.add_get("/camera.jpg", self._camera_jpeg)
        runner = web.AppRunner(app, access_log=None)
        await runner.setup()
        try:
            site = web.TCPSite(runner, self.host, self.port)
            await site.start()
        except OSError as error:
            self._error = error
            self._ready.set()
            await runner.cleanup()
            return
        host, port = runner.addresses[0][:2]
        self.url = f"http://{f'[{host}]' if ':' in host else host}:{port}/"
        self._ready.set()
        await self._closing.wait()
        await runner.cleanup()

    def _state_bytes(self) -> tuple[int, Optional[bytes]]:
        """The newest snapshot's version and JSON, made once per snapshot; no JSON before the first."""
        version, snapshot = self.slot.get()
        if snapshot is None:
            return version, None
        if self._state[0] != version:
            self._state = (version, snapshot.to_json())
        return self._state

    async def _page(self, _request: web.Request) -> web.FileResponse:
        return web.FileResponse(_STATIC / "index.html")

    async def _script(self, _request: web.Request) -> web.FileResponse:
        return web.FileResponse(_STATIC / "live.js")

    async def _state_json(self, _request: web.Request) -> web.Response:
        _version, body = self._state_bytes()
        if body is None:
            return web.Response(status=503, text="the mission has not started yet")
        return web.Response(body=body, content_type="application/json")

    async def _camera_jpeg(self, _request: web.Request) -> web.Response:
        _version, snapshot = self.slot.get()
        frame = None if snapshot is None else snapshot.frame
        if frame is None:
            return web.Response(status=404, text="no camera frame yet")
        detections = snapshot.detections
        key = (frame.stamp, None if detections is None else detections.stamp)
        if self._camera[0] != key:
            ok, jpeg = cv2.imencode(".jpg", camera_picture(frame, detections),
                                    [cv2.IMWRITE_JPEG_QUALITY, _JPEG_QUALITY])
            if not ok:
                return web.Response(status=500, text="the camera frame could not be encoded")
            self._camera = (key, jpeg.tobytes())
        return web.Response(body=self._camera[1], content_type="image/jpeg",
                            headers={"Cache-Control": "no-store"})

    async def _events(self, request: web.Request) -> web.StreamResponse:
        response = web.StreamResponse(headers={"Content-Type": "text/event-stream", "Cache-Control": "no-store"})
        await response.prepare(request)
        sent = -1
        self._streams += 1
        try:
            while True:
                closing = self._closing.is_set()
                version, body = self._state_bytes()
                if body is not None and version != sent:
                    await response.write(b"data: " + body + b"\n\n")
                    sent = version
                if closing:
                    break  # after one last push: the page ends on how the mission ended
                try:
                    await asyncio.wait_for(self._closing.wait(), PUSH_PERIOD_S)
                except asyncio.TimeoutError:
                    pass
        except ConnectionResetError:
            pass  # the page was closed: nothing of the mission depends on it
        finally:
            self._streams -= 1
        return response
