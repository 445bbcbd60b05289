#!/usr/bin/env bash
# Runs the perception tests against OpenCV 4.6, the version Ubuntu 24.04 (ROS 2
# Jazzy) ships, whose ArUco module has only the old free-function API
# (cv2.aruco.detectMarkers). The main suite runs on the venv's OpenCV 4.7+ and so
# exercises cv2.aruco.ArucoDetector; this run exercises the other path, and
# tests/perception/test_aruco_api_path.py checks which one was in use.
#
# OpenCV 4.6's ArUco lives in the contrib build, so the wheel is
# opencv-contrib-python-headless (the plain 4.6 wheel has no cv2.aruco). It goes
# into its own folder with a numpy 1.x that it was built for, put ahead of the
# venv on PYTHONPATH for this run only. Idempotent; works from any directory.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
python="$root/.venv/bin/python"
target="$root/.venv/opencv46"
wanted="4.6.0"

installed_version() {
  PYTHONPATH="$target" "$python" -c "import cv2; print(cv2.__version__)" 2>/dev/null || true
}

if [[ "$(installed_version)" != "$wanted" ]]; then
  echo "opencv46: installing OpenCV $wanted (contrib, headless) into $target"
  rm -rf "$target"
  log="$(mktemp)"
  if ! "$python" -m pip install --quiet --disable-pip-version-check --target "$target" \
        "opencv-contrib-python-headless==4.6.0.66" "numpy<2" > "$log" 2>&1; then
    grep -v "^WARNING: Location '" "$log" >&2 || true
    rm -f "$log"
    echo "opencv46: installing OpenCV $wanted failed" >&2
    exit 1
  fi
  rm -f "$log"
  if [[ "$(installed_version)" != "$wanted" ]]; then
    echo "opencv46: $target does not import as OpenCV $wanted" >&2
    exit 1
  fi
fi

cd "$root"
echo "opencv46: running tests/perception on OpenCV $(installed_version)"
PYTHONPATH="$target" "$python" -m pytest -q -p no:cacheprovider tests/perception "$@"
