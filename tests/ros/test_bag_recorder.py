"""Recorded MCAP files hold rosbag2-style schemas and messages that deserialise as sent."""
import math

from geometry_msgs.msg import TwistStamped
from mcap.reader import make_reader
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import LaserScan

from bt_executor.ros.bag_recorder import BagRecorder, schema_text


def test_schema_carries_the_definition_and_its_dependencies():
    text = schema_text("geometry_msgs/msg/TwistStamped")
    assert "std_msgs/Header header" in text and "Twist twist" in text
    assert "MSG: std_msgs/Header" in text
    assert "MSG: builtin_interfaces/Time" in text
    assert "MSG: geometry_msgs/Vector3" in text
    assert text.count("MSG: geometry_msgs/Vector3") == 1


def test_messages_round_trip_through_the_file(tmp_path):
    path = tmp_path / "run" / "mission.mcap"
    scan = LaserScan(angle_min=-3.1, angle_increment=0.0175, range_min=0.15, range_max=12.0,
                     ranges=[1.0, 2.0, math.inf])
    twist = TwistStamped()
    twist.twist.linear.x = 0.2
    with BagRecorder(path) as bag:
        bag.write("/tb01/scan", scan, 1.5)
        bag.write("/tb01/cmd_vel", twist, 1.6)
        bag.write("/tb01/cmd_vel", twist, 1.7)
        assert not path.exists()  # only the partial file exists until close
    assert path.exists() and not any(p.name.endswith(".partial") for p in path.parent.iterdir())
    with open(path, "rb") as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == "ros2"
        seen = []
        for schema, channel, message in reader.iter_messages():
            assert schema.encoding == "ros2msg" and channel.message_encoding == "cdr"
            cls = LaserScan if schema.name == "sensor_msgs/msg/LaserScan" else TwistStamped
            seen.append((channel.topic, message.log_time, deserialize_message(message.data, cls)))
    assert [(t, n) for t, n, _ in seen] == [("/tb01/scan", 1_500_000_000), ("/tb01/cmd_vel", 1_600_000_000),
                                            ("/tb01/cmd_vel", 1_700_000_000)]
    assert list(seen[0][2].ranges)[:2] == [1.0, 2.0] and math.isinf(seen[0][2].ranges[2])
    assert seen[1][2].twist.linear.x == 0.2
