"""The robot namespace comes from ROS_DOMAIN_ID, padded to two digits, else tb10; a
relative name resolves under it, an absolute one (the arm's, by default) stays."""

import pytest

from bt_executor.ros.namespace import controller_logger, default_robot_namespace, shipped_topics, topic


@pytest.mark.parametrize("domain, expected", [("9", "tb09"), ("0", "tb00"), ("42", "tb42"), ("123", "tb123"),
                                              (" 7 ", "tb07")])
def test_a_numeric_domain_id_names_the_robot(domain, expected):
    assert default_robot_namespace({"ROS_DOMAIN_ID": domain}) == expected


@pytest.mark.parametrize("environ", [{}, {"ROS_DOMAIN_ID": ""}, {"ROS_DOMAIN_ID": "abc"}, {"ROS_DOMAIN_ID": "-3"},
                                     {"ROS_DOMAIN_ID": "4.5"}])
def test_without_a_numeric_domain_id_the_course_default_tb10_is_used(environ):
    assert default_robot_namespace(environ) == "tb10"


def test_the_process_environment_is_read_by_default(monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", "31")
    assert default_robot_namespace() == "tb31"


@pytest.mark.parametrize("namespace, name, expected", [
    ("tb10", "q_learning/reward", "/tb10/q_learning/reward"),
    ("/tb09/", "q_learning/robot_action/", "/tb09/q_learning/robot_action"),
    ("tb09", "/joint_states", "/joint_states"),
    ("tb09", "/arm_controller/joint_trajectory", "/arm_controller/joint_trajectory"),
    ("tb09", "arm_controller/joint_trajectory", "/tb09/arm_controller/joint_trajectory"),
    ("robots/tb01", "scan", "/robots/tb01/scan"),
    ("", "scan", "/scan"),
])
def test_topics_are_absolute_names_under_the_namespace(namespace, name, expected):
    assert topic(namespace, name) == expected


@pytest.mark.parametrize("namespace, name, named", [
    ("tb-10", "scan", "robot namespace 'tb-10'"),
    ("10tb", "scan", "robot namespace '10tb'"),
    ("tb10", "q learning/reward", "topic name 'q learning/reward'"),
    ("tb10//x", "scan", "robot namespace 'tb10//x'"),
    ("tb10", "", "topic name ''"),
    ("tb10", "/", "topic name '/'"),
    ("tb-10", "/joint_states", "robot namespace 'tb-10'"),
    ("tb10", "/arm controller/joint_trajectory", "topic name '/arm controller/joint_trajectory'"),
])
def test_a_name_that_is_not_a_ros_name_is_refused_with_the_part_named(namespace, name, named):
    with pytest.raises(ValueError, match=named):
        topic(namespace, name)


def test_the_default_names_are_the_real_robots_the_arm_in_the_root_namespace():
    names = shipped_topics()
    resolved = {field: topic("tb09", getattr(names, field)) for field in ("joint_states", "arm_trajectory",
                                                                          "gripper_action", "cmd_vel", "scan")}
    assert resolved == {"joint_states": "/joint_states", "arm_trajectory": "/arm_controller/joint_trajectory",
                        "gripper_action": "/gripper_controller/gripper_cmd", "cmd_vel": "/tb09/cmd_vel",
                        "scan": "/tb09/scan"}


@pytest.mark.parametrize("arm_topic, logger", [
    ("/arm_controller/joint_trajectory", "arm_controller"),
    ("/tb01/arm_controller/joint_trajectory", "tb01.arm_controller"),
])
def test_a_controllers_logger_is_named_after_its_node(arm_topic, logger):
    assert controller_logger(arm_topic) == logger
