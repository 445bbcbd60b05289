"""The live view's server: the page, the state as JSON and as server-sent events,
the camera frame with detections as JPEG; an address it cannot listen on is refused."""
import json
import socket
import time
import urllib.error
import urllib.request

import cv2
import numpy as np
import py_trees
import pytest

from bt_executor.common.latest_value import LatestValue
from bt_executor.live.address import parse_address
from bt_executor.live.server import LiveServer
from bt_executor.robot.types import CameraFrame
from bt_executor.trees.live_snapshot import LiveSnapshot, TreeShape

RUNNING = py_trees.common.Status.RUNNING


def _snapshot(tick, frame=None):
    return LiveSnapshot(tick=tick, time=tick * 0.1,
                        shape=TreeShape(names=("root", "approach"), kinds=("Parallel", "Approach"), parents=(-1, 0)),
                        statuses=(RUNNING, RUNNING), feedback=("", "0.4 m to go"), frame=frame, detections=None,
                        pose=None, sightings=(), target=None, plan=(), recoveries=())


@pytest.fixture
def served():
    slot = LatestValue()
    server = LiveServer(slot=slot, host="127.0.0.1", port=0)
    url = server.start()
    yield slot, url
    server.stop()


def _get(url):
    with urllib.request.urlopen(url, timeout=10) as response:
        return response.status, response.headers.get_content_type(), response.read()


def test_before_the_first_snapshot_the_state_says_the_mission_has_not_started(served):
    _slot, url = served
    with pytest.raises(urllib.error.HTTPError) as refused:
        _get(url + "state.json")
    assert refused.value.code == 503


def test_the_page_its_script_and_the_state_as_json(served):
    slot, url = served
    slot.put(_snapshot(7))

    status, kind, page = _get(url)
    assert status == 200 and kind == "text/html" and b'id="tree"' in page and b'src="live.js"' in page
    assert b"EventSource" in _get(url + "live.js")[2]
    _status, kind, body = _get(url + "state.json")
    state = json.loads(body)
    assert kind == "application/json" and state["tick"] == 7 and state["running"] == [0, 1]
    assert state["tree"][1] == {"parent": 0, "name": "approach", "kind": "Approach", "status": "RUNNING",
                                "feedback": "0.4 m to go"}


def test_events_push_each_new_snapshot(served):
    slot, url = served
    slot.put(_snapshot(1))
    with urllib.request.urlopen(url + "events", timeout=10) as stream:
        assert stream.headers.get_content_type() == "text/event-stream"
        first = _next_event(stream)
        slot.put(_snapshot(2))
        second = _next_event(stream)
    assert (first["tick"], second["tick"]) == (1, 2)


def _next_event(stream):
    while True:
        line = stream.readline()
        assert line, "the stream ended"
        if line.startswith(b"data: "):
            return json.loads(line[len(b"data: "):])


def test_the_camera_frame_is_served_as_jpeg(served):
    slot, url = served
    with pytest.raises(urllib.error.HTTPError) as missing:
        _get(url + "camera.jpg")
    assert missing.value.code == 404
    image = np.zeros((250, 250, 3), np.uint8)
    image[:, 125:] = (0, 0, 255)
    slot.put(_snapshot(3, CameraFrame(stamp=0.3, image=image, camera_matrix=np.eye(3))))

    _status, kind, body = _get(url + "camera.jpg")

    decoded = cv2.imdecode(np.frombuffer(body, np.uint8), cv2.IMREAD_COLOR)
    assert kind == "image/jpeg" and decoded.shape == (250, 250, 3)
    assert decoded[100, 200, 2] > 200 and decoded[100, 50, 2] < 30


def test_an_address_in_use_is_refused_naming_it():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(OSError, match=f"127.0.0.1:{port}"):
            LiveServer(slot=LatestValue(), host="127.0.0.1", port=port).start()


@pytest.mark.parametrize("text, address", [
    ("8080", ("127.0.0.1", 8080)), (":0", ("127.0.0.1", 0)), ("0.0.0.0:9000", ("0.0.0.0", 9000)),
    ("[::1]:8080", ("::1", 8080)), ("robot.local:80", ("robot.local", 80)),
])
def test_an_address_is_host_and_port_or_the_port_alone_for_this_computer(text, address):
    assert parse_address(text, "--serve") == address


@pytest.mark.parametrize("text", ["", "localhost", "host:http", "127.0.0.1:70000", "::1:80", "a b:80", "-1"])
def test_a_bad_address_is_refused_naming_where_it_came_from(text):
    with pytest.raises(ValueError, match=r"^--serve must be HOST:PORT or PORT"):
        parse_address(text, "--serve")


def test_stopping_ends_an_open_stream_after_a_last_push_of_the_newest_state():
    slot = LatestValue()
    server = LiveServer(slot=slot, host="127.0.0.1", port=0)
    url = server.start()
    slot.put(_snapshot(1))
    with urllib.request.urlopen(url + "events", timeout=10) as stream:
        assert _next_event(stream)["tick"] == 1
        slot.put(_snapshot(2))
        server.stop()
        assert _next_event(stream)["tick"] == 2
        assert stream.read().strip() == b""  # the stream ended


def test_the_server_counts_the_pages_reading_its_events_and_a_closed_one_goes():
    slot = LatestValue()
    server = LiveServer(slot=slot, host="127.0.0.1", port=0)
    url = server.start()
    try:
        slot.put(_snapshot(1))
        with urllib.request.urlopen(url + "events", timeout=10) as stream:
            _next_event(stream)
            assert server.open_streams == 1
        # The server learns of a closed page when it next writes to it.
        for tick in range(2, 100):
            slot.put(_snapshot(tick))
            if server.open_streams == 0:
                break
            time.sleep(0.1)
        assert server.open_streams == 0
    finally:
        server.stop()
