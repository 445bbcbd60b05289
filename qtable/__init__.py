"""The world model of the course's Q-learning task, Q-learning itself, and the planner.

Plain Python and numpy: no ROS. ``bt_executor.ros.q_learning_node`` drives the learner
over ROS 2 topics; ``train_offline`` runs it in-process against the reward model.
"""
