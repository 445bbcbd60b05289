"""The robot namespace comes from ROS_DOMAIN_ID, padded to two digits, else tb10."""
import pytest

from bt_executor.namespace import default_robot_namespace, topic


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
    ("/tb09/", "/q_learning/robot_action", "/tb09/q_learning/robot_action"),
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
])
def test_a_name_that_is_not_a_ros_name_is_refused_with_the_part_named(namespace, name, named):
    with pytest.raises(ValueError, match=named):
        topic(namespace, name)
