"""The camera's memory: tubes standing at tags, tags seen without their tube, and the
belief corrected from it."""
import math

import pytest

from bt_executor.mission.detections import FrameDetections, TagTarget
from bt_executor.mission.mission_state import MissionState
from bt_executor.mission.world_sightings import WorldSightings, observed_state
from bt_executor.robot.pose_history import Pose2D
from scripted_robot import CAMERA_MATRIX, smeared, tag_detection, tube_detection


def _frame(stamp, tubes=(), tags=()):
    return FrameDetections(stamp=stamp, tubes=tuple(t for t in tubes if t), tags=tuple(tags),
                           camera_matrix=CAMERA_MATRIX, image_height=250, pose=Pose2D(0.0, 0.0, 0.0))


def _look(sightings, frames, start, tubes=(), tags=()):
    for index in range(frames):
        sightings.update(_frame(start + 0.1 * index, tubes, tags))


def test_a_tube_standing_in_front_of_a_tag_is_seen_at_it_after_a_few_frames(parameters):
    sightings = WorldSightings(parameters.mission.tubes, parameters.geometry.camera)
    tag = tag_detection(3, 1.2, 0.0)
    tube = tube_detection("pink", 1.05, 0.05)

    _look(sightings, 1, 1.0, [tube], [tag])
    assert not sightings.seen_at("pink", 3, since=0.0)
    _look(sightings, 1, 1.1, [tube], [tag])

    assert sightings.seen_at("pink", 3, since=0.0)
    assert not sightings.seen_at("pink", 3, since=1.2)
    assert not sightings.seen_at("green", 3, since=0.0)


def test_a_tube_too_near_for_its_foot_to_show_stands_at_a_tag_just_beyond_it(parameters):
    # A tube nearer than its foot shows (from about 0.30 m with the stock camera), the board just behind it.
    sightings = WorldSightings(parameters.mission.tubes, parameters.geometry.camera)
    tube = tube_detection("pink", 0.27, 0.0)
    assert tube.bbox[1] + tube.bbox[3] >= 249

    _look(sightings, 2, 1.0, [tube], [tag_detection(3, 0.43, 0.0)])

    assert sightings.seen_at("pink", 3, since=0.0)


def test_a_tube_too_near_for_its_foot_to_show_stands_short_of_a_farther_tag(parameters):
    # A tube just set down (or slipped) in front of the robot, a tag 0.4 m behind it.
    sightings = WorldSightings(parameters.mission.tubes, parameters.geometry.camera)

    _look(sightings, 5, 1.0, [tube_detection("pink", 0.27, 0.0)], [tag_detection(3, 0.68, 0.0)])

    assert not sightings.seen_at("pink", 3, since=0.0)


def test_a_tube_hiding_a_tag_lately_seen_stands_at_its_remembered_spot_but_never_makes_it_absent(parameters):
    # Randomized seed 3207: the tube set down in front of tag 3 hid the marker's lower
    # edge from every distance, so the placement was never seen and was re-done.
    config = parameters.mission.tubes
    sightings = WorldSightings(config, parameters.geometry.camera)
    _look(sightings, 1, 1.0, [], [tag_detection(3, 1.2, 0.0)])

    _look(sightings, config.absent_frames + 1, 5.0, [tube_detection("pink", 1.05, 0.05)])
    assert sightings.seen_at("pink", 3, since=5.0)
    _look(sightings, config.absent_frames + 1, 6.0, [])
    assert not sightings.gone_from("green", 3, since=0.0)


def test_a_tag_not_seen_for_longer_than_its_memory_judges_no_tube(parameters):
    config = parameters.mission.tubes
    sightings = WorldSightings(config, parameters.geometry.camera)
    _look(sightings, 1, 1.0, [], [tag_detection(3, 1.2, 0.0)])

    _look(sightings, 5, 1.1 + config.hidden_tag_memory_s, [tube_detection("pink", 1.05, 0.05)])

    assert not sightings.seen_at("pink", 3, since=0.0)


def test_a_tag_seen_clearly_without_the_tube_counts_as_gone_only_after_enough_frames(parameters):
    config = parameters.mission.tubes
    sightings = WorldSightings(config, parameters.geometry.camera)
    tag = tag_detection(3, 1.2, 0.0)
    _look(sightings, 2, 1.0, [tube_detection("pink", 1.05, 0.0)], [tag])

    _look(sightings, config.absent_frames - 1, 2.0, [], [tag])
    assert not sightings.gone_from("pink", 3, since=0.0)
    _look(sightings, 1, 3.0, [], [tag])

    assert sightings.gone_from("pink", 3, since=0.0)
    assert not sightings.seen_at("pink", 3, since=0.0)


def test_a_tag_too_far_off_centre_says_nothing_about_absence(parameters):
    sightings = WorldSightings(parameters.mission.tubes, parameters.geometry.camera)

    _look(sightings, 10, 1.0, [], [tag_detection(3, 1.2, 0.5)])

    assert not sightings.gone_from("pink", 3, since=0.0)


def test_the_belief_is_corrected_from_what_was_seen(parameters):
    config = parameters.mission.tubes
    sightings = WorldSightings(config, parameters.geometry.camera)
    state = MissionState(positions=(3, 0, 0), verified=frozenset({"pink"}), changed_at=(0.5, 0.0, 0.0))
    # Tag 3 seen without pink (it was moved), green seen standing at tag 1.
    _look(sightings, config.absent_frames, 1.0, [], [tag_detection(3, 1.2, 0.0)])
    _look(sightings, 2, 2.0, [tube_detection("green", 0.75, 0.0)], [tag_detection(1, 0.9, 0.0)])

    observation = observed_state(state, sightings, now=3.0)

    assert observation.state.positions == (0, 1, 0)
    assert observation.state.verified == frozenset({"green"})
    assert observation.changes == ("pink is no longer at tag 3", "green is already at tag 1")


def test_sightings_older_than_the_belief_do_not_undo_it(parameters):
    config = parameters.mission.tubes
    sightings = WorldSightings(config, parameters.geometry.camera)
    _look(sightings, config.absent_frames, 1.0, [], [tag_detection(3, 1.2, 0.0)])
    state = MissionState(positions=(3, 0, 0), changed_at=(5.0, 0.0, 0.0))

    assert observed_state(state, sightings, now=6.0).changes == ()


def test_a_tube_lying_where_it_stood_is_remembered_as_lying(parameters):
    sightings = WorldSightings(parameters.mission.tubes, parameters.geometry.camera)
    sightings.update(_frame(1.0, [tube_detection("blue", 1.0, 0.0)]))

    _look(sightings, 5, 2.0, [tube_detection("blue", 1.0, 0.0, standing=False)])

    assert sightings.lying == {"blue": 2.4}
    assert sightings.seen_fallen("blue", 5)


def test_a_standing_tube_smeared_wide_by_a_turn_is_not_seen_lying(parameters):
    sightings = WorldSightings(parameters.mission.tubes, parameters.geometry.camera)
    sightings.update(_frame(1.0, [tube_detection("blue", 1.0, 0.0)]))

    _look(sightings, 5, 2.0, [smeared(tube_detection("blue", 1.0, 0.0), streak=30)])

    assert sightings.lying == {} and not sightings.seen_fallen("blue", 1)


def test_a_lying_blob_away_from_where_the_tube_stood_or_never_seen_standing_is_not_the_tube(parameters):
    # A flat thing of nearly the tube's colour (the randomized world's decoy) lies at
    # least 0.35 m from every tube: seen lying, it must not have the tube given up on.
    sightings = WorldSightings(parameters.mission.tubes, parameters.geometry.camera)
    _look(sightings, 8, 1.0, [tube_detection("green", 1.2, 0.2, standing=False)])
    assert sightings.lying == {} and not sightings.seen_fallen("green", 1)

    sightings.update(_frame(2.0, [tube_detection("green", 0.8, -0.3)]))
    _look(sightings, 8, 3.0, [tube_detection("green", 1.2, 0.2, standing=False)])
    assert not sightings.seen_fallen("green", 1)


def test_a_lying_blob_of_a_tube_never_seen_standing_is_fallen_only_for_one_who_asks(parameters):
    # Knocked over before the start, or a decoy: a person asked can tell, the tree alone
    # must not give the tube up for a decoy.
    config = parameters.mission.tubes
    sightings = WorldSightings(config, parameters.geometry.camera)
    _look(sightings, config.fallen_frames, 1.0, [tube_detection("pink", 0.8, 0.1, standing=False)])

    assert sightings.seen_fallen("pink", config.fallen_frames, unconfirmed=True)
    assert not sightings.seen_fallen("pink", config.fallen_frames)
    _look(sightings, 1, 2.0, [tube_detection("pink", 1.2, -0.3)])
    assert not sightings.seen_fallen("pink", config.fallen_frames, unconfirmed=True)


def test_the_heading_to_a_remembered_tag_is_from_where_the_robot_now_stands(parameters):
    sightings = WorldSightings(parameters.mission.tubes, parameters.geometry.camera)
    _look(sightings, 2, 1.0, tags=[tag_detection(2, 1.0, 0.0)])
    seen = sightings.last_seen(TagTarget(2))

    assert sightings.heading_to(TagTarget(2), Pose2D(seen.x, seen.y - 1.0, 3.0)) == pytest.approx(math.pi / 2.0)
    assert sightings.heading_to(TagTarget(3), Pose2D(0.0, 0.0, 0.0)) is None


def test_a_tube_at_a_hidden_tags_remembered_spot_is_not_taken_as_set_down_there_by_someone(parameters):
    # Randomized seed 3705: a tube nudged beside tag 1, judged at its remembered spot, was never fetched.
    config = parameters.mission.tubes
    sightings = WorldSightings(config, parameters.geometry.camera)
    _look(sightings, 1, 1.0, [], [tag_detection(1, 0.9, 0.0)])
    _look(sightings, config.present_frames, 5.0, [tube_detection("green", 0.78, 0.0)])

    assert sightings.seen_at("green", 1, since=0.0)
    assert not sightings.seen_at("green", 1, since=0.0, tag_in_view=True)
    assert observed_state(MissionState(), sightings, now=6.0).changes == ()

    _look(sightings, config.present_frames, 7.0, [tube_detection("green", 0.78, 0.0)], [tag_detection(1, 0.9, 0.0)])
    assert sightings.seen_at("green", 1, since=0.0, tag_in_view=True)
    assert observed_state(MissionState(), sightings, now=8.0).changes == ("green is already at tag 1",)


def test_a_tube_at_a_far_tag_is_not_taken_as_set_down_there_by_someone(parameters):
    # Seed 3705 again: from 1.4 m a tube 0.45 m short of the tag showed within at_tag_radius of it.
    config = parameters.mission.tubes
    sightings = WorldSightings(config, parameters.geometry.camera)
    far = config.set_down_by_others_view_max + 0.3

    _look(sightings, config.present_frames + 3, 1.0, [tube_detection("green", far - 0.15, 0.0)],
          [tag_detection(1, far, 0.0)])

    assert sightings.seen_at("green", 1, since=0.0)
    assert not sightings.seen_at("green", 1, since=0.0, tag_in_view=True)


def test_a_tube_is_judged_at_a_tag_by_its_centre_not_by_the_near_edge_of_its_foot(parameters):
    # Randomized seed 3708: set down 0.11 m out from tag 2, its near edge was seen 0.2 m
    # short of the tag's spot; the box holds the tube's centre, a radius beyond.
    config = parameters.mission.tubes
    sightings = WorldSightings(config, parameters.geometry.camera)
    near_edge = 0.57 - config.at_tag_radius - 0.01

    _look(sightings, 3, 1.0, [tube_detection("blue", near_edge, 0.0)], [tag_detection(2, 0.57, 0.0)])

    assert sightings.seen_at("blue", 2, since=0.0)
