"""One whole mission over DDS: ``world_sim`` and ``bt_executor`` as separate processes.

This is ``mission_sim --ros``. The two processes talk over DDS on the loopback
interface, in a ROS domain of their own (reserved with a lock file, so parallel
runs on one host never share one), optionally through a local Fast DDS discovery
server as in the course lab. The executor runs on the simulator's ``/clock``
(``use_sim_time``). When the executor exits, the simulator is stopped and writes
its ground truth; the mission is judged from that truth exactly as in-process
(every tube standing in front of its goal tag), and the report has the fields of
``mission_runner.MissionReport``.
"""
from __future__ import annotations

import contextlib
import errno
import fcntl
import json
import os
import signal
import socket
import subprocess
import sys
import sysconfig
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Optional

from bt_executor.common.atomic_files import atomic_write_text
from bt_executor.harness.mission_report_writer import write_over_dds
from bt_executor.harness.mission_runner import MissionReport
from bt_executor.mission.parameters import load_parameters
from bt_executor.sim.faults import FaultSet
from bt_executor.sim.judge import disagreement, tubes_at_goal

BIN = Path(sys.executable).parent
# Domains 1..99 are reserved through lock files; 0 is the lab default and other
# test suites here use 100 and up.
DOMAIN_RANGE = range(1, 100)
_LOCK_DIR = Path(tempfile.gettempdir()) / "bt_executor_ros_domains"
# Wall seconds a process gets to exit after SIGINT before it is killed.
_EXIT_GRACE_S = 10.0
# Wall seconds allowed beyond the mission timeout (scaled by the real-time factor)
# for start-up, the stow and the shutdown.
_WALL_MARGIN_S = 60.0


class DdsMissionError(RuntimeError):
    """The DDS mission could not be run (a process would not start); the message says which and why."""


@dataclass(frozen=True)
class DdsMissionRun:
    """A finished mission over DDS.

    Args:
        report: judged as in-process; ``report.as_dict()`` is what ``mission_sim`` prints.
        truth: the simulator's last ground truth (``world_sim``'s ``truth_path`` JSON).
        executor: what the executor reported (``bt_executor``'s ``report_path`` JSON), if it wrote one.
        executor_exit_code: the executor's exit code.
        domain_id: the ROS domain the run used.
        namespace: the robot namespace.
        logs: each process's name to the text it printed.
        report_index: the mission report's ``index.html``, when one was asked for and written.
        report_problem: why the asked-for report was not written (the executor left none).
    """

    report: MissionReport
    truth: dict
    executor: Optional[dict]
    executor_exit_code: int
    domain_id: int
    namespace: str
    logs: dict[str, str]
    report_index: Optional[Path] = None
    report_problem: Optional[str] = None


@contextlib.contextmanager
def reserved_domain(candidates: range = DOMAIN_RANGE) -> Iterator[int]:
    """Reserves a ROS domain id for as long as the ``with`` block runs.

    Each id has a lock file; an id whose lock another process holds is skipped,
    and the search starts at an offset from the pid so parallel runs spread out.

    Yields:
        The reserved domain id.

    Raises:
        DdsMissionError: every id in ``candidates`` is taken.
    """
    _LOCK_DIR.mkdir(parents=True, exist_ok=True)
    start = os.getpid() % len(candidates)
    for offset in range(len(candidates)):
        domain = candidates[(start + offset) % len(candidates)]
        handle = open(_LOCK_DIR / f"domain_{domain}.lock", "w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as error:
            handle.close()
            if error.errno in (errno.EAGAIN, errno.EACCES):
                continue
            raise
        try:
            yield domain
        finally:
            handle.close()
        return
    raise DdsMissionError(f"every ROS domain id {candidates.start}..{candidates.stop - 1} is in use "
                          f"(locks under {_LOCK_DIR})")


def free_udp_port() -> int:
    """Returns a UDP port on 127.0.0.1 that is free right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def discovery_server_command(port: int) -> tuple[list[str], dict[str, str]]:
    """Returns the command and environment that start a Fast DDS discovery server
    on ``127.0.0.1:port`` (server id 0), and finds the venv's shared libraries for it.

    Clients use it with ``ROS_DISCOVERY_SERVER=127.0.0.1:<port>``.
    """
    site = Path(sysconfig.get_paths()["purelib"])
    libraries = [str(BIN.parent / "lib"), *(str(p) for p in sorted(site.glob("ros_*.libs")))]
    inherited = os.environ.get("LD_LIBRARY_PATH")
    env = dict(os.environ, LD_LIBRARY_PATH=os.pathsep.join(libraries + ([inherited] if inherited else [])))
    return [str(BIN / "fast-discovery-server"), "-i", "0", "-l", "127.0.0.1", "-p", str(port)], env


def ros_environment(domain_id: int, discovery_server: Optional[str] = None,
                    base: Optional[Mapping[str, str]] = None) -> dict[str, str]:
    """Returns the environment for a ROS process of a run.

    Args:
        domain_id: the run's ``ROS_DOMAIN_ID``.
        discovery_server: ``host:port`` of a discovery server, or ``None`` for
            multicast discovery limited to this host.
        base: the environment to start from (default: this process's).
    """
    env = dict(os.environ if base is None else base)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env.pop("ROS_DISCOVERY_SERVER", None)
    env.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
    if discovery_server:
        env["ROS_DISCOVERY_SERVER"] = discovery_server
    else:
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return env


def world_sim_command(namespace: str, seed: int, faults: FaultSet, real_time_factor: float, truth_path: Path,
                      ros_arguments: Sequence[str] = (), world: str = "nominal") -> list[str]:
    """Returns the ``world_sim`` command line of a run.

    Args:
        namespace: the robot namespace (also the node's namespace).
        seed: the world's seed.
        faults: the faults to inject.
        real_time_factor: sim seconds per wall second.
        truth_path: where the ground truth is written.
        ros_arguments: more ROS arguments, e.g. ``("-r", "/clock:=/tb01/clock")``.
        world: the world kind, ``nominal`` or ``randomized`` (drawn from the seed).
    """
    return [str(BIN / "world_sim"), "--ros-args", "-r", f"__ns:=/{namespace}",
            *_parameters(robot_namespace=namespace, seed=seed, faults=str(faults), world=world,
                         real_time_factor=float(real_time_factor), truth_path=str(truth_path)),
            *ros_arguments]


def executor_command(namespace: str, q_matrix_path: Path, report_path: Path, ros_arguments: Sequence[str] = (),
                     executable: Optional[Path] = None) -> list[str]:
    """Returns the ``bt_executor`` command line of a run on sim time.

    Args:
        namespace: the robot namespace (the node's namespace, which the executor's
            ``robot_namespace`` defaults to).
        q_matrix_path: the Q-matrix file.
        report_path: where the executor writes its report.
        ros_arguments: more ROS arguments, e.g. ``("-p", "tick_rate_hz:=10.0")``.
        executable: the program (default: the venv's ``bt_executor``).
    """
    return [str(executable or BIN / "bt_executor"), "--ros-args", "-r", f"__ns:=/{namespace}",
            *_parameters(q_matrix_path=str(q_matrix_path), use_sim_time=True, report_path=str(report_path)),
            *ros_arguments]


def stop_process(process: subprocess.Popen, grace_s: float = _EXIT_GRACE_S) -> int:
    """Sends SIGINT, waits up to ``grace_s``, then kills; returns the exit code."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=grace_s)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    return process.returncode


def run_mission_over_dds(seed: int, q_matrix_path: str | Path, faults: Optional[FaultSet] = None, *,
                         real_time_factor: float = 3.0, discovery_server: bool = False,
                         work_dir: str | Path | None = None, render_tree_dir: str | Path | None = None,
                         timeout_s: Optional[float] = None, serve: Optional[str] = None,
                         report_dir: str | Path | None = None, world: str = "nominal") -> DdsMissionRun:
    """Runs one mission with ``world_sim`` and ``bt_executor`` as processes over DDS.

    Args:
        seed: the world's seed.
        q_matrix_path: the trained Q-matrix file the executor loads.
        faults: the faults to inject (none by default).
        real_time_factor: sim seconds per wall second.
        discovery_server: discover through a Fast DDS discovery server started on a
            free loopback port for the run, as in the course lab.
        work_dir: where the logs, the ground truth and the executor's report are kept
            (default: a temporary folder, removed afterwards).
        render_tree_dir: when given, the executor renders its running tree there.
        timeout_s: wall seconds before the executor is interrupted (default: the
            mission timeout over the real-time factor, plus a margin).
        serve: when given (``HOST:PORT``), the executor serves its live view there.
        report_dir: when given, the mission report (``index.html`` ...) goes there: the
            executor's own, redrawn with the simulator's truth (``write_over_dds``).
        world: the world kind, ``nominal`` or ``randomized``; world_sim draws the same
            world from the seed as an in-process mission does.

    Returns:
        The judged run.

    Raises:
        DdsMissionError: a process could not be started or the simulator left no truth.
        KeyboardInterrupt: passed on after the executor stopped the robot; with ``report_dir``,
            the report of the mission so far is written first, and the interrupt's
            ``report_index`` names its ``index.html`` (``None`` when it could not be written).
    """
    faults = faults or FaultSet()
    if not real_time_factor > 0.0:
        raise ValueError(f"real_time_factor must be positive, got {real_time_factor}")
    q_matrix_path = Path(q_matrix_path).resolve()
    if timeout_s is None:
        timeout_s = load_parameters().mission.timeouts.mission_s / real_time_factor + _WALL_MARGIN_S
    with contextlib.ExitStack() as stack:
        folder = Path(work_dir) if work_dir is not None else Path(stack.enter_context(
            tempfile.TemporaryDirectory(prefix="mission_over_dds_")))
        folder.mkdir(parents=True, exist_ok=True)
        domain = stack.enter_context(reserved_domain())
        namespace = f"tb{domain:02d}"
        processes = ProcessGroup(folder)
        stack.callback(processes.stop_all)
        server = None
        if discovery_server:
            port = free_udp_port()
            command, server_env = discovery_server_command(port)
            processes.start("fast-discovery-server", command, server_env)
            server = f"127.0.0.1:{port}"
        env = ros_environment(domain, server)
        truth_path, report_path = folder / "world_truth.json", folder / "executor_report.json"
        for stale in (truth_path, report_path):  # a reused folder must not judge by an old run
            stale.unlink(missing_ok=True)
        extra = () if render_tree_dir is None else ("-p", f"render_tree_dir:={Path(render_tree_dir).resolve()}")
        if serve is not None:
            extra += ("-p", f"serve:={serve}")
        executor_report_dir = folder / "executor_report"
        if report_dir is not None:
            extra += ("-p", f"report_dir:={executor_report_dir}")
        world = processes.start("world_sim", world_sim_command(namespace, seed, faults, real_time_factor,
                                                               truth_path, world=world), env)
        executor = processes.start("bt_executor", executor_command(namespace, q_matrix_path, report_path, extra),
                                   env)
        try:
            code = executor.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            code = stop_process(executor)
        except KeyboardInterrupt as interrupt:
            if report_dir is not None:
                # Stopped first: the executor writes its report, world_sim its last truth.
                stop_process(executor)
                stop_process(world)
                interrupt.report_index = _report_so_far(interrupt, truth_path, report_path, executor_report_dir,
                                                        seed, faults, executor.returncode, report_dir)
            raise
        finally:
            stop_process(executor)
            stop_process(world)
        logs = processes.logs()
        truth = _read_json(truth_path)
        if truth is None:
            raise DdsMissionError(f"world_sim left no ground truth in {truth_path}; its log:\n{logs['world_sim']}")
        executor_report = _read_json(report_path)
        report = judge(truth, executor_report, code, seed, faults, logs["bt_executor"])
        index, problem = None, None
        if report_dir is not None:
            try:
                index = write_over_dds(executor_report_dir, truth, report.as_dict(), report_dir)
            except (OSError, ValueError, KeyError) as error:
                problem = f"bt_executor left no mission report in {executor_report_dir} ({error})"
        return DdsMissionRun(report=report, truth=truth, executor=executor_report, executor_exit_code=code,
                             domain_id=domain, namespace=namespace, logs=logs, report_index=index,
                             report_problem=problem)


def _report_so_far(interrupt: KeyboardInterrupt, truth_path: Path, report_path: Path, executor_report_dir: Path,
                   seed: int, faults: FaultSet, executor_exit_code: int, report_dir: str | Path) -> Optional[Path]:
    """Writes the report of a mission cut short into ``report_dir``; returns its ``index.html``,
    or ``None`` when a process left too little to write it from."""
    truth, executor = _read_json(truth_path), _read_json(report_path)
    if truth is None or executor is None:
        return None
    name = signal.Signals(getattr(interrupt, "signum", signal.SIGINT)).name
    summary = {**judge(truth, executor, executor_exit_code, seed, faults).as_dict(), "success": False,
               "interrupted": name, "failure_reason": f"interrupted by {name}"}
    try:
        return write_over_dds(executor_report_dir, truth, summary, report_dir)
    except (OSError, ValueError, KeyError):
        return None


def judge(truth: dict, executor: Optional[dict], executor_exit_code: int, seed: int, faults: FaultSet,
          executor_log: str = "") -> MissionReport:
    """Returns the mission report: the outcome from the world's truth, the rest from the executor.

    Args:
        truth: ``world_sim``'s ground truth at the end.
        executor: the executor's report, or ``None`` when it wrote none.
        executor_exit_code: its exit code.
        seed: the world's seed.
        faults: the faults injected.
        executor_log: its output, quoted when it left no report.
    """
    tubes = truth["tubes"]
    executor = executor or {}
    success = tubes_at_goal(tubes, truth["goal"])
    reason = None
    if not success:
        if executor.get("failure_reason"):
            reason = executor["failure_reason"]
        elif not executor:
            tail = " | ".join(executor_log.strip().splitlines()[-3:])
            reason = f"bt_executor exited with code {executor_exit_code} without a report: {tail}"
        else:
            reason = disagreement(tubes, truth["goal"])
    return MissionReport(
        seed=seed,
        faults=sorted(faults.enabled),
        plan=executor.get("plan", ""),
        success=success,
        final_state=list(truth["placement"]),
        sim_seconds=float(executor.get("clock_seconds", truth["sim_time"])),
        wall_seconds=float(executor.get("wall_seconds", 0.0)),
        ticks=int(executor.get("ticks", 0)),
        ticks_skipped=int(executor.get("ticks_skipped", 0)),
        actions=[list(action) for action in executor.get("actions", [])],
        recoveries=list(executor.get("recoveries", [])),
        failure_reason=reason,
        tree_status=executor.get("tree_status", "UNKNOWN"),
        collisions=int(truth["collisions"]),
        tubes=tubes,
        world=truth.get("world", {"kind": "nominal"}),
    )


def save_dds_run(run: DdsMissionRun, out_dir: str | Path) -> list[Path]:
    """Writes ``mission.json`` (the report), ``world_truth.json`` (the simulator's last
    ground truth, with the robot's path) and each process's log under ``out_dir``, atomically.

    Returns:
        The files written.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = [
        atomic_write_text(out_dir / "mission.json", json.dumps(run.report.as_dict(), indent=2) + "\n"),
        atomic_write_text(out_dir / "world_truth.json", json.dumps(run.truth, indent=2) + "\n"),
    ]
    written += [atomic_write_text(out_dir / f"{name}.log", text) for name, text in sorted(run.logs.items())]
    return written


class ProcessGroup:
    """The processes of one run, each printing into its own log file ``<folder>/<name>.log``.

    Args:
        folder: where the log files go.
    """

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.running: dict[str, tuple[subprocess.Popen, IO]] = {}

    def start(self, name: str, command: list[str], env: Mapping[str, str]) -> subprocess.Popen:
        """Starts ``command`` as ``name`` with ``env``; its output goes to ``<name>.log``.

        Raises:
            DdsMissionError: the program cannot be started.
        """
        log = (self.folder / f"{name}.log").open("w")
        try:
            process = subprocess.Popen(command, env=dict(env), stdout=log, stderr=subprocess.STDOUT)
        except OSError as error:
            log.close()
            raise DdsMissionError(f"cannot start {name} ({command[0]}): {error.strerror}") from None
        self.running[name] = (process, log)
        return process

    def stop_all(self) -> None:
        """Stops every process still running (SIGINT, then a kill after a grace time)."""
        # Executors first, so they stop their robots while the simulators still listen.
        for name in sorted(self.running, key=lambda n: not n.startswith("bt_executor")):
            process, log = self.running[name]
            stop_process(process)
            log.close()

    def log(self, name: str) -> str:
        """Returns what the process ``name`` printed so far."""
        return (self.folder / f"{name}.log").read_text(errors="replace")

    def logs(self) -> dict[str, str]:
        """Returns each process's name to what it printed so far."""
        return {name: self.log(name) for name in self.running}


def _parameters(**values: object) -> list[str]:
    arguments = []
    for name, value in values.items():
        text = ("true" if value else "false") if isinstance(value, bool) else str(value)
        arguments += ["-p", f"{name}:={text}"]
    return arguments


def _read_json(path: Path) -> Optional[dict]:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None
