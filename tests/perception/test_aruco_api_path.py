"""The ArUco API path in use is the one this OpenCV has: ``ArucoDetector`` from 4.7 on,
the free ``detectMarkers`` of 4.6 before (tools/test_opencv46.sh runs this suite on 4.6)."""
from __future__ import annotations

import cv2

from bt_executor.perception.aruco_tags import ARUCO_DETECTOR_API, LEGACY_API, TagDetector, aruco_api


def test_the_api_path_matches_the_opencv_version(perception_config):
    major, minor = (int(part) for part in cv2.__version__.split(".")[:2])
    expected = ARUCO_DETECTOR_API if (major, minor) >= (4, 7) else LEGACY_API
    assert aruco_api() == expected
    assert TagDetector(tuning=perception_config.tags.detector).api == expected
