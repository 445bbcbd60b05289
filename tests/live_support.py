"""Helpers of the live view's tests: the state as a script reads it, and waiting for it."""
import json
import time
import urllib.error
import urllib.request


def state(url):
    """The state from ``/state.json``; ``None`` before the mission's first snapshot (503)."""
    try:
        with urllib.request.urlopen(url + "state.json", timeout=10) as response:
            return json.load(response)
    except urllib.error.HTTPError as error:
        assert error.code == 503, error
        return None


def running_tips(url, process):
    """The running node's name in each state read every 0.3 s until ``process`` ends."""
    tips = set()
    while process.poll() is None:
        try:
            current = state(url)
        except OSError:
            break  # the mission ended and its server with it
        if current is not None:
            tips.add(current["tree"][current["running"][-1]]["name"] if current["running"] else "")
        time.sleep(0.3)
    return tips
