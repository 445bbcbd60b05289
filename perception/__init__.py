"""Perception over plain numpy arrays (no rclpy).

``colour_blobs`` finds the pink, green and blue tubes, ``aruco_tags`` finds the
course's ArUco tags and their distance, ``lidar_range`` reads the range at a
bearing from a scan, ``image_decode`` turns ``CompressedImage`` bytes into a BGR
image and ``camera_model`` converts pixels to bearings. ``perception_config``
loads all of ``config/perception.yaml`` (through ``config_fields``);
``hsv_calibration`` suggests colour ranges from a frame and ``annotation`` draws
what was found.
"""
