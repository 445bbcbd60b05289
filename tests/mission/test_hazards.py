"""The base's hazards as the tree judges them: only a recent report counts, and the
backup limit holds a reverse back only once the base has not followed it for a while."""
from bt_executor.mission.hazards import BackupLimitWatch, recent_hazard
from bt_executor.robot.types import Hazard, Hazards


def test_a_hazard_counts_only_in_a_recent_vector_and_of_a_kind_asked_for():
    hazards = Hazards(stamp=10.0, detections=(Hazard(kind="backup_limit", frame_id="base_link"),))

    assert recent_hazard(hazards, ("backup_limit",), now=10.4, max_age=0.5) == hazards.detections[0]
    assert recent_hazard(hazards, ("backup_limit",), now=10.6, max_age=0.5) is None
    assert recent_hazard(hazards, ("bump",), now=10.1, max_age=0.5) is None
    assert recent_hazard(None, ("bump",), now=10.1, max_age=0.5) is None


def test_a_reverse_is_held_back_once_unfollowed_at_the_reported_limit_for_the_blocked_time():
    watch = BackupLimitWatch(blocked_s=0.5)

    assert not watch.held_back(1.0, limit_reported=True, reverse_unfollowed=True)
    assert not watch.held_back(1.4, limit_reported=True, reverse_unfollowed=True)
    assert watch.held_back(1.5, limit_reported=True, reverse_unfollowed=True)


def test_the_limit_alone_or_a_base_that_moves_back_starts_the_wait_over():
    watch = BackupLimitWatch(blocked_s=0.5)
    watch.held_back(1.0, limit_reported=True, reverse_unfollowed=True)

    assert not watch.held_back(1.3, limit_reported=True, reverse_unfollowed=False)
    assert not watch.held_back(1.6, limit_reported=True, reverse_unfollowed=True)
    assert not watch.held_back(1.8, limit_reported=False, reverse_unfollowed=True)
    watch.held_back(2.0, limit_reported=True, reverse_unfollowed=True)
    watch.reset()
    assert not watch.held_back(2.6, limit_reported=True, reverse_unfollowed=True)
