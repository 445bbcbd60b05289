#!/usr/bin/env bash
# Creates .venv with the pinned ROS 2 Jazzy wheels, builds the interface
# packages into it and installs bt_executor in editable mode. Idempotent: a
# stamp over the inputs makes a second run a no-op.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
venv="$root/.venv"
python="${PYTHON:-python3}"
stamp="$venv/.bt_executor_setup_stamp"

# The package folders and executables decide what gets installed; output folders
# such as demo_output/ do not.
inputs_hash() {
  (cd "$root" && { cat requirements.txt pyproject.toml setup.py setup.cfg package.xml tools/setup_env.sh \
     $(find interfaces -type f | sort); ls -d */__init__.py mains/*_main.py; } | sha256sum | cut -d' ' -f1)
}

want="$(inputs_hash)"
if [[ -f "$stamp" && "$(cat "$stamp")" == "$want" && -x "$venv/bin/python" ]]; then
  echo "setup: .venv is up to date"
  exit 0
fi

# pip's own warnings about unused local index folders are noise here; real
# errors still print and stop the set-up.
pip_quiet() {
  local log
  log="$(mktemp)"
  if ! "$venv/bin/pip" --quiet --disable-pip-version-check "$@" > "$log" 2>&1; then
    grep -v "^WARNING: Location '" "$log" >&2
    rm -f "$log"
    echo "setup: pip $* failed" >&2
    exit 1
  fi
  rm -f "$log"
}

if [[ ! -x "$venv/bin/python" ]]; then
  echo "setup: creating $venv"
  "$python" -m venv "$venv"
fi
echo "setup: installing pinned wheels (requirements.txt)"
pip_quiet install -r "$root/requirements.txt"
"$venv/bin/python" -c "import rclpy, cv2, py_trees, ruckig" \
  || { echo "setup: the Python dependencies did not install" >&2; exit 1; }

# The message wheels' CMake exports name the wheel builder's include paths;
# point them at this venv's Python and numpy so dependent packages configure.
"$venv/bin/python" - "$venv" <<'PY'
import numpy, pathlib, sys, sysconfig
builder = "/opt/python/cp311-cp311"
swaps = {
    builder + "/include/python3.11": sysconfig.get_paths()["include"],
    builder + "/lib/python3.11/site-packages/numpy/_core/include": numpy.get_include(),
}
for path in pathlib.Path(sys.argv[1], "share").glob("*/cmake/*.cmake"):
    text = path.read_text()
    if builder in text:
        for old, new in swaps.items():
            text = text.replace(old, new)
        path.write_text(text)
PY

build_interface() {
  local src="$1" name
  name="$(basename "$src")"
  local build="$root/build/interfaces/$name"
  echo "setup: building interface package $name"
  mkdir -p "$build"
  if ! (cd "$build" \
        && PATH="$venv/bin:$PATH" cmake "$src" -DCMAKE_INSTALL_PREFIX="$venv" -DCMAKE_PREFIX_PATH="$venv" \
             -DPython3_EXECUTABLE="$venv/bin/python" -DBUILD_TESTING=OFF > cmake.log 2>&1 \
        && PATH="$venv/bin:$PATH" make -j2 install > make.log 2>&1); then
    echo "setup: building $name failed; the end of the log:" >&2
    tail -n 40 "$build/cmake.log" "$build/make.log" >&2 || true
    exit 1
  fi
}

build_interface "$root/interfaces/q_learning_interfaces"
build_interface "$root/interfaces/bt_executor_interfaces"
# A wire-compatible subset stands in only where no real package is importable, so a
# real ROS installation's package is never shadowed; the marker tells our own earlier
# build from a real install.
build_compat() {
  local name="$1" probe="$2"
  if "$venv/bin/python" -c "import $probe" 2>/dev/null \
     && [[ ! -f "$venv/share/$name/.bt_executor_compat" ]]; then
    echo "setup: using the installed $name"
  else
    build_interface "$root/interfaces/compat/$name"
    touch "$venv/share/$name/.bt_executor_compat"
  fi
}

build_compat control_msgs control_msgs.action
build_compat irobot_create_msgs irobot_create_msgs.msg

echo "setup: installing bt_executor (editable)"
pip_quiet install --no-deps --no-build-isolation -e "$root"
"$venv/bin/python" "$root/tools/install_ros2_run_layout.py" "$venv"
echo "$want" > "$stamp"
echo "setup: done"
