"""The slot between the tree and the live view: the newest value and its version."""
import threading

from bt_executor.common.latest_value import LatestValue


def test_empty_then_the_newest_value_with_a_version_per_put():
    slot = LatestValue()
    assert slot.get() == (0, None)
    slot.put("a")
    slot.put("b")
    assert slot.get() == (2, "b")


def test_a_reader_on_another_thread_never_sees_a_version_go_back():
    slot = LatestValue()
    seen = []

    def read():
        for _ in range(2000):
            seen.append(slot.get()[0])

    reader = threading.Thread(target=read)
    reader.start()
    for value in range(2000):
        slot.put(value)
    reader.join()
    assert seen == sorted(seen)
    assert slot.get() == (2000, 1999)
