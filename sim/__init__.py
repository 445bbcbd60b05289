"""The embedded simulator: a seeded TurtleBot 4 + OpenMANIPULATOR-X world in plain numpy
and OpenCV (no rclpy).

``world`` (:class:`~bt_executor.sim.world.SimWorld`) ties together the static ``layout``,
the ``base``, ``arm`` and ``gripper`` models, the ``grasp`` envelope, the ``tubes``, the
``camera`` renderer and the ``lidar``, and injects ``faults``. ``robot_adapter``
(:class:`~bt_executor.sim.robot_adapter.SimRobot`) is the robot interface the behaviour
tree drives; ``topdown`` draws the world from above; ``reward`` is the course's rule.
Every parameter lives in ``config/sim.yaml`` (read by ``config``).
"""
