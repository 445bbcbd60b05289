"""``mission_sim``: whole missions in the simulator, one or a campaign of many.

    mission_sim [--seed N] [--q-matrix PATH] [--faults none|all|NAME,...] [--world nominal|randomized]
                [--out DIR]
                [--record [PATH]] [--namespace NS] [--hsv PATH] [--mission-config PATH]
                [--serve HOST:PORT] [--real-time-factor F] [--operator none|scripted] [--json]
    mission_sim --campaign K [--first-seed S] [--jobs J] [--faults ...] [--out DIR] [--resume] [--json]
    mission_sim --campaign K --backend ray [--ray-address HOST:PORT] [--retries N] ...
    mission_sim --campaign K --set FILE.KEY=V1,V2 [--set ...] ...   (a campaign per combination)
    mission_sim --ros ...   (the same over DDS: world_sim and bt_executor as processes)

Without a Q-matrix one is trained offline first; an untrained one is refused unless
``--allow-untrained`` is given. A mission's outcome is judged from
the simulated world (every tube standing in front of its goal tag). With ``--json``
the last line printed is one JSON object: the mission's report, or the campaign's
summary. ``--out`` gets the mission report (``index.html`` with the path, the
timeline, key camera frames and ``mission.json``; with ``--ros`` the executor's own
report redrawn with world_sim's truth), or a campaign's ``campaign.json``.
``--record`` writes the run's topics to an MCAP file (default ``<out>/mission.mcap``).
``--serve`` serves the live view of a single mission while it runs (``HOST:PORT``,
or ``PORT`` for 127.0.0.1 only; port 0 picks a free one): the address is printed
before the mission starts; with ``--ros`` the ``bt_executor`` process serves it.
``--real-time-factor F`` paces an in-process mission to at most F sim seconds per
wall second, for a person watching; without it the mission runs as fast as it can.
With ``--ros`` it is world_sim's rate (default 3): 1 runs the robot at its own speed,
which a loaded host keeps up with.
``--operator scripted`` (in-process) runs the tree with mission.yaml's ``operator: ask``
and a scripted person answering its requests: it stands a fallen tube upright in the
simulator and answers ``done``, and answers ``skip`` to what it cannot fix; every
request and answer is in the report.
Exit codes: 0 success (every mission), 1 a mission failed, 2 bad input, 130
interrupted by SIGINT, 143 by SIGTERM. Either signal stops the robot (and with
``--ros`` the ``world_sim`` and ``bt_executor`` processes; with ``--jobs`` the
workers) and keeps what ran so far: ``--out`` then gets the partial mission report,
or the campaign's ``campaign.json`` of the missions finished, marked ``interrupted``.

A campaign runs its missions in this process, in ``--jobs`` worker processes, or with
``--backend ray`` as Ray tasks (a local instance, or the cluster at ``--ray-address``);
every mission gets the Q-matrix and the configuration files by value, and
``campaign.json`` records their sha256. ``campaign.json`` is rewritten (atomically) as
each mission finishes; ``--resume`` runs only the seeds it does not hold yet. With
``--set`` the campaign runs once per combination of the values given, and
``campaign.json`` and the page ``index.html`` beside it hold a summary per combination.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import signal
import socket
import sys
import tempfile
import time
import traceback
from pathlib import Path
from types import FrameType
from typing import Callable, NoReturn, Optional

import numpy as np
import py_trees

from bt_executor.common.atomic_files import atomic_write_text
from bt_executor.common.config_bundle import ConfigBundle
from bt_executor.common.latest_value import LatestValue
from bt_executor.common.output_paths import check_writable_file, check_writable_folder
from bt_executor.harness.campaign import (
    Backend, in_process_mission, local_backend, mission_line, run_campaign, summarise,
)
from bt_executor.harness.campaign_errors import BackendUnavailable, CampaignTaskError, MissionCrashed
from bt_executor.harness.campaign_progress import CampaignProgress
from bt_executor.harness.mission_over_dds import DdsMissionError, run_mission_over_dds, save_dds_run
from bt_executor.harness.mission_recording import MissionRecorder
from bt_executor.harness.mission_report_writer import ReportCapture
from bt_executor.harness.mission_runner import run_mission
from bt_executor.harness.scripted_operator import ScriptedOperator, asking
from bt_executor.harness.sweep import Sweep, configured, parse_sets
from bt_executor.live.address import parse_address
from bt_executor.live.server import LiveServer
from bt_executor.mains.exit_status import EXIT_FAILED, exit_with
from bt_executor.mission.parameters import Parameters, load_parameters
from bt_executor.qtable.planner import PlanError, check_trained, plan
from bt_executor.qtable.q_matrix_io import load_q_matrix, save_q_matrix
from bt_executor.qtable.training import train_offline
from bt_executor.report.campaign_report import write_campaign_report
from bt_executor.report.html_report import foreign_frames
from bt_executor.ros.namespace import FALLBACK_NAMESPACE, topic
from bt_executor.ros.ros_startup import stop_signals_to
from bt_executor.sim.config import REAL_TIME_FACTOR, SEED, WORLD_KINDS, load_randomized_ranges
from bt_executor.sim.faults import FaultSet
from bt_executor.sim.world import SimWorld
from bt_executor.trees.live_snapshot import LiveSnapshot

# Who answers the tree's operator requests in-process: nobody (the tree asks not), or a script.
OPERATORS = ("none", "scripted")
INTERRUPTED = "mission_sim: interrupted by {signal}; the robot was stopped and its arm sent to stow"


class Interrupted(KeyboardInterrupt):
    """A stop signal arrived: the run winds down as on Ctrl-C, and exits with 128 + its number.

    Args:
        signum: the signal's number.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


class _FirstStopSignal:
    """Raises ``Interrupted`` at the first SIGINT or SIGTERM and ignores the later ones,
    so that a repeated signal does not cut short the stopping of the robot and the children."""

    def __init__(self) -> None:
        self.received: Optional[int] = None

    def __call__(self, signum: int, _frame: Optional[FrameType]) -> None:
        if self.received is None:
            self.received = signum
            raise Interrupted(signum)


class BadInput(ValueError):
    """A command-line value that cannot be used; the text says which and why."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        # argparse would print the usage and exit; one line and exit code 2 from main instead.
        raise BadInput(message)


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="mission_sim", description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, default=0, help="the world's seed for one mission (default 0)")
    parser.add_argument("--campaign", type=int, metavar="K", help="run K missions, seeds --first-seed onward")
    parser.add_argument("--first-seed", type=int, default=0, metavar="S", help="a campaign's first seed")
    parser.add_argument("--jobs", type=int, default=1, metavar="J", help="a campaign's worker processes")
    parser.add_argument("--backend", choices=("local", "ray"), default="local",
                        help="where a campaign's missions run: this machine's processes (default) or Ray tasks")
    parser.add_argument("--ray-address", metavar="HOST:PORT",
                        help="the Ray cluster to join (default: start a local Ray instance)")
    parser.add_argument("--retries", type=int, default=2, metavar="N",
                        help="runs again of a mission whose worker process died (default 2)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=V1[,V2...]",
                        help="a campaign per value of a config key, e.g. mission.approach_tag.cruise_speed=0.2,0.3; "
                             "several --set run every combination")
    parser.add_argument("--resume", action="store_true",
                        help="run only the seeds that --out's campaign.json does not hold yet")
    parser.add_argument("--q-matrix", help="a trained Q-matrix file; trained offline when left out")
    parser.add_argument("--allow-untrained", action="store_true",
                        help="run a Q-matrix that looks untrained (all zero or negative along its plan)")
    parser.add_argument("--faults", default="none", help="none, all, or a comma-separated list of fault names")
    parser.add_argument("--world", default="nominal", choices=WORLD_KINDS,
                        help="nominal (default), or randomized: each seed draws its room, objects and sensors "
                             "within config/sim.yaml's randomized: ranges")
    parser.add_argument("--out", help="folder for the mission report (or a campaign's campaign.json)")
    parser.add_argument("--record", nargs="?", const="", metavar="PATH",
                        help="record the run's topics to an MCAP file (default <out>/mission.mcap)")
    parser.add_argument("--namespace", default=FALLBACK_NAMESPACE, help="robot namespace of the recorded topics")
    parser.add_argument("--hsv", help="perception config (HSV ranges) instead of config/perception.yaml")
    parser.add_argument("--mission-config", help="mission parameters instead of config/mission.yaml")
    parser.add_argument("--ros", action="store_true", help="run over DDS with world_sim and bt_executor processes")
    parser.add_argument("--serve", metavar="HOST:PORT",
                        help="serve the live view of the mission there (PORT alone: on 127.0.0.1)")
    parser.add_argument("--real-time-factor", type=float, metavar="F",
                        help="pace a single mission to at most F sim seconds per wall second (with --ros: "
                             "world_sim's rate, default 3)")
    parser.add_argument("--operator", choices=OPERATORS, default="none",
                        help="scripted: the tree asks (operator: ask) and a scripted person in the simulator "
                             "answers (in-process only)")
    parser.add_argument("--json", action="store_true", help="print the report or summary as JSON on the last line")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the mission or the campaign; returns the exit code."""
    # SIGTERM too: left at its default it would kill this process and orphan the children.
    with stop_signals_to(_FirstStopSignal()):
        try:
            return _run(argv)
        except KeyboardInterrupt as interrupt:
            print(INTERRUPTED.format(signal=_signal_name(interrupt)), file=sys.stderr)
            return 128 + interrupt.signum if isinstance(interrupt, Interrupted) else 130


def _run(argv: list[str] | None) -> int:
    try:
        args = _parser().parse_args(argv)
        _check_arguments(args)
        _check_outputs(args)
        faults = FaultSet.parse(args.faults)
        parameters = None
        if args.hsv or args.mission_config:
            parameters = load_parameters(mission_path=args.mission_config, perception_path=args.hsv)
        if args.q_matrix:
            q_matrix = load_q_matrix(args.q_matrix)
        else:
            started = time.perf_counter()
            q_matrix = train_offline().q
            print(f"trained a Q-matrix offline in {time.perf_counter() - started:.2f} s")
        steps = plan(q_matrix)
        if not args.allow_untrained:
            check_trained(steps, opt_in="--allow-untrained")
        sweep = parse_sets(args.set)
        # Checked here, before any mission: a bad value ends the run at once, not a night later.
        shipped = ConfigBundle.shipped() if args.campaign is not None else None
        configurations = [(settings, configured(shipped, settings)) for settings in sweep.combinations()] \
            if shipped is not None else []
        if args.world == "randomized" and shipped is None:
            load_randomized_ranges()  # a campaign's are checked with its configuration, above
    except PlanError as error:
        return exit_with(f"mission_sim: no plan: {_source(args)}{_one_line(error)}")
    except (ValueError, OSError) as error:
        return exit_with(f"mission_sim: bad input: {_one_line(error)}")
    try:
        if args.campaign is not None:
            return _campaign(args, q_matrix, sweep, configurations)
        return _single(args, q_matrix, faults, parameters)
    except (BadInput, BackendUnavailable) as error:
        # Found only once the campaign starts: a campaign.json to resume, a cluster to join.
        return exit_with(f"mission_sim: bad input: {_one_line(error)}")
    except DdsMissionError as error:
        return exit_with(f"mission_sim: the mission over DDS could not run: {error}", EXIT_FAILED)
    except OSError as error:
        return exit_with(f"mission_sim: cannot write the results: {error}")


def _check_arguments(args: argparse.Namespace) -> None:
    # world_sim's seed range, so a seed --ros would pass on is refused here, not by world_sim.
    for option, seed in (("--seed", args.seed), ("--first-seed", args.first_seed)):
        problem = SEED.problem(seed)
        if problem is not None:
            raise BadInput(f"{option} {problem}")
    if args.campaign is not None and args.campaign < 1:
        raise BadInput(f"--campaign must be at least 1 mission, got {args.campaign}")
    if args.campaign is not None and SEED.problem(args.first_seed + args.campaign - 1) is not None:
        raise BadInput(f"--first-seed {args.first_seed} with --campaign {args.campaign} runs seeds beyond "
                       f"{SEED.describe()}")
    if args.jobs < 1:
        raise BadInput(f"--jobs must be at least 1, got {args.jobs}")
    if args.campaign is not None and (args.record is not None or args.hsv or args.mission_config):
        raise BadInput("--record, --hsv and --mission-config apply to a single mission, not to --campaign")
    if args.ros and (args.record is not None or args.hsv or args.mission_config or args.jobs != 1):
        raise BadInput("--ros runs with the shipped configuration and --jobs 1; record over DDS with ros2 bag")
    if args.serve is not None:
        if args.campaign is not None:
            raise BadInput("--serve applies to a single mission, not to --campaign")
        parse_address(args.serve, "--serve")
    if args.real_time_factor is not None:
        if args.campaign is not None:
            raise BadInput("--real-time-factor paces a single mission, not --campaign")
        problem = REAL_TIME_FACTOR.problem(args.real_time_factor)
        if problem is not None:
            raise BadInput(f"--real-time-factor {problem}")
    if args.campaign is None and (args.backend != "local" or args.ray_address or args.resume or args.set):
        raise BadInput("--backend, --ray-address, --resume and --set apply to --campaign")
    if args.ros and args.operator != "none":
        raise BadInput("--operator scripted reaches into the in-process simulator; leave it out with --ros")
    if args.ros and args.set:
        raise BadInput("--set changes the configuration in-process missions are shipped; --ros runs the shipped one")
    if args.ray_address and args.backend != "ray":
        raise BadInput("--ray-address needs --backend ray")
    if args.backend == "ray" and (args.ros or args.jobs != 1):
        raise BadInput("--backend ray runs in-process missions, one Ray task per CPU of the cluster: "
                       "leave out --ros and --jobs")
    if args.retries < 0:
        raise BadInput(f"--retries must be at least 0, got {args.retries}")
    if args.resume and not args.out:
        raise BadInput("--resume needs --out, the folder of the campaign.json to resume")
    topic(args.namespace, "scan")


def _check_outputs(args: argparse.Namespace) -> None:
    """Checks every output path before the work, so the results of a long run are never
    lost at its end for want of a folder."""
    if args.out:
        check_writable_folder(args.out, "--out")
        foreign = foreign_frames(args.out) if args.campaign is None else []
        if foreign:
            raise BadInput(f"--out {args.out}: {foreign[0]} was not written by a mission report and a new report "
                           f"could replace it ({len(foreign)} such file(s) in {foreign[0].parent}); choose a new "
                           f"or empty folder")
    if args.record is not None:
        check_writable_file(_bag_path(args), "--record")


def _signal_name(interrupt: KeyboardInterrupt) -> str:
    return signal.Signals(interrupt.signum).name if isinstance(interrupt, Interrupted) else "SIGINT"


def _keep_traceback(args: argparse.Namespace, crash: MissionCrashed) -> Optional[Path]:
    """Writes the traceback of what a mission raised to ``--out``'s ``crash_seed_<S>.txt``."""
    if not args.out or crash.__cause__ is None:
        return None
    path = Path(args.out) / f"crash_seed_{crash.seed}.txt"
    atomic_write_text(path, "".join(traceback.format_exception(crash.__cause__)))
    return path


def _one_line(error: Exception) -> str:
    # Some loaders quote a YAML parser's multi-line message; one line keeps it greppable.
    return " ".join(line.strip() for line in str(error).splitlines() if line.strip())


def _source(args: argparse.Namespace) -> str:
    return f"{args.q_matrix}: " if args.q_matrix else ""


def _single(args: argparse.Namespace, q_matrix: np.ndarray, faults: FaultSet,
            parameters: Optional[Parameters]) -> int:
    if args.ros:
        serve = _executor_address(args.serve) if args.serve is not None else None
        try:
            report = _dds_mission(q_matrix, faults, args.world, args.out, serve, args.real_time_factor)(args.seed)
        except KeyboardInterrupt as interrupt:
            _save_interrupted(args, faults, None, interrupt)
            raise
        _print_mission(report)
        if args.json:
            print(json.dumps(report))
        return 0 if report["success"] else 1
    capture = ReportCapture() if args.out else None
    recorder = MissionRecorder(_bag_path(args), args.namespace) if args.record is not None else None
    observers = [observer for observer in (capture, recorder) if observer is not None]
    live: Optional[LatestValue[LiveSnapshot]] = LatestValue() if args.serve is not None else None
    server = _serve(args.serve, live) if live is not None else None
    try:
        scripted = args.operator == "scripted"
        if scripted:
            parameters = asking(parameters or load_parameters())
        run = run_mission(args.seed, q_matrix, faults, parameters, on_tick=_each(observers) if observers else None,
                          robot_factory=recorder.robot_factory if recorder else None, live=live,
                          real_time_factor=args.real_time_factor, world=args.world,
                          operator=ScriptedOperator if scripted else None)
    except BaseException as error:
        # What was recorded up to an interruption is kept: it shows how the run ended.
        if recorder is not None:
            recorder.close()
        if isinstance(error, KeyboardInterrupt):
            _save_interrupted(args, faults, capture, error)
        raise
    finally:
        if server is not None:
            server.stop()
    if recorder is not None:
        recorder.finish(run.world)
    report = run.report
    _print_mission(report.as_dict())
    if capture is not None:
        print(f"wrote {capture.write(run, args.out)}")
    if recorder is not None:
        print(f"wrote {_bag_path(args)} ({recorder.count} messages)")
    if args.json:
        print(json.dumps(report.as_dict()))
    return 0 if report.success else 1


def _executor_address(address: str) -> str:
    """The ``HOST:PORT`` the ``bt_executor`` process is to serve at (port 0 resolved
    here, so the address can be printed), said before the processes start."""
    host, port = parse_address(address, "--serve")
    if port == 0:
        try:
            with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as probe:
                probe.bind((host, 0))
                port = probe.getsockname()[1]
        except OSError as error:
            raise BadInput(f"--serve {address}: cannot listen there: {error}") from None
    shown = f"[{host}]" if ":" in host else host
    print(f"live view at http://{shown}:{port}/ (served by bt_executor once it starts)", flush=True)
    return f"{shown}:{port}"


def _serve(address: str, live: LatestValue[LiveSnapshot]) -> LiveServer:
    """Starts the live view's server and says where it is.

    Raises:
        BadInput: the address cannot be listened on.
    """
    host, port = parse_address(address, "--serve")
    server = LiveServer(slot=live, host=host, port=port)
    try:
        url = server.start()
    except OSError as error:
        raise BadInput(f"--serve {address}: {error}") from None
    print(f"live view at {url}", flush=True)
    return server


def _campaign(args: argparse.Namespace, q_matrix: np.ndarray, sweep: Sweep,
              configurations: list[tuple[dict, ConfigBundle]]) -> int:
    """Runs the campaign once per configuration (one without ``--set``); returns the exit code."""
    # What every mission runs on, recorded so that a result can be traced to it (and a
    # resumed campaign is refused when it changed).
    common = {"faults": args.faults, "world": args.world, "operator": args.operator, "first_seed": args.first_seed,
              "missions_planned": args.campaign,
              "backend": args.backend,
              "q_matrix_sha256": hashlib.sha256(np.ascontiguousarray(q_matrix, dtype=float).tobytes()).hexdigest()}
    before = _earlier_campaign(args) if args.resume else None
    finished: list[dict] = []

    def write(current: dict) -> Optional[Path]:
        if not args.out:
            return None
        if not sweep.keys:
            return _write_campaign(args.out, current)
        stopped = {"interrupted": current["interrupted"]} if "interrupted" in current else {}
        return _write_campaign(args.out, {"sweep": list(sweep.keys), **common, **stopped,
                                          "combinations": [*finished, current]})

    for settings, config in configurations:
        record = {**common, "settings": settings, "config_sha256": config.sha256()}
        earlier = _resumed(args, before, record) if before is not None else []
        done = _one_configuration(args, q_matrix, config, record, earlier, write,
                                  label="".join(f"{key}={value} " for key, value in settings.items()))
        if done is None:
            return 1
        finished.append(done)
    if args.out:
        written = finished[0] if not sweep.keys else {"sweep": list(sweep.keys), **common, "combinations": finished}
        print(f"wrote {_write_campaign(args.out, written)}")
        print(f"wrote {write_campaign_report(args.out, finished, sweep.keys)}")
    summaries = [{key: value for key, value in done.items() if key not in _RECORDED} for done in finished]
    if args.json:
        print(json.dumps({key: value for key, value in summaries[0].items() if key != "settings"} if not sweep.keys
                         else {"sweep": list(sweep.keys), "combinations": summaries}))
    return 0 if all(summary["successes"] == summary["missions"] for summary in summaries) else 1


# Entries of campaign.json that record what ran, beside the summary's figures.
_RECORDED = ("faults", "world", "operator", "first_seed", "missions_planned", "backend", "q_matrix_sha256",
             "config_sha256",
             "reports")


def _one_configuration(args: argparse.Namespace, q_matrix: np.ndarray, config: ConfigBundle, record: dict,
                       earlier: list[dict], write: Callable[[dict], Optional[Path]], label: str) -> Optional[dict]:
    """Runs the campaign's seeds (those not in ``earlier``) on one configuration; returns its
    summary with ``record`` and the reports, or None when a mission was lost for good."""
    done = {report["seed"] for report in earlier}
    seeds = [seed for seed in range(args.first_seed, args.first_seed + args.campaign) if seed not in done]
    mission = _dds_mission(q_matrix, FaultSet.parse(args.faults), args.world, None) if args.ros \
        else in_process_mission(q_matrix, args.faults, config, args.world, args.operator)
    reports = list(earlier)
    progress = CampaignProgress(args.campaign, sys.stderr, done=len(earlier),
                                failed=sum(1 for report in earlier if not report["success"]))
    if earlier:
        print(f"{label}resuming: {len(earlier)} of {args.campaign} missions done, {len(seeds)} to run")

    def on_result(report: dict) -> None:
        reports.append(report)
        progress.clear()
        print(label + mission_line(report), flush=True)
        progress.update(report)
        write({**summarise(reports), **record, "reports": _by_seed(reports)})

    started = time.perf_counter()
    try:
        summary = run_campaign(mission, seeds, on_result=on_result, backend=_backend(args), earlier=earlier)
    except KeyboardInterrupt as interrupt:
        # The missions finished so far are kept; the pool or Ray has stopped its workers.
        path = write({**summarise(reports), "interrupted": _signal_name(interrupt), **record,
                      "reports": _by_seed(reports)})
        if path is not None:
            print(f"wrote {path} ({len(reports)} of {args.campaign} missions)")
        raise
    except CampaignTaskError as error:
        # A mission lost for good (its retries spent, or it raised): what finished is in
        # campaign.json; a raise is a defect, its traceback kept to report it by.
        kept = _keep_traceback(args, error) if isinstance(error, MissionCrashed) else None
        print(f"mission_sim: {_one_line(error)}{f' (a defect; traceback in {kept})' if kept else ''}; "
              f"{len(reports)} of {args.campaign} missions are done"
              f"{' (--resume runs the rest)' if args.out else ''}", file=sys.stderr)
        return None
    wall = time.perf_counter() - started
    ran = reports[len(earlier):]
    summary["wall_seconds"] = round(wall, 3)
    summary["real_time_factor"] = round(sum(float(r["sim_seconds"]) for r in ran) / wall, 2) if wall > 0 else None
    print(f"{label}{summary['successes']}/{summary['missions']} missions succeeded "
          f"({100.0 * summary['success_rate']:.1f} %), sim s per mission: median {summary['sim_seconds_median']:.1f}, "
          f"p95 {summary['sim_seconds_p95']:.1f}; {summary['collisions']} collision(s); {wall:.1f} wall s, "
          f"{summary['real_time_factor']}x real time")
    return {**summary, **record, "reports": _by_seed(reports)}


def _backend(args: argparse.Namespace) -> Backend:
    if args.backend == "ray":
        # Imported here only: nothing else of mission_sim needs Ray installed.
        from bt_executor.harness.ray_backend import ray_backend

        return ray_backend(address=args.ray_address, retries=args.retries)
    return local_backend(args.jobs, retries=args.retries)


def _earlier_campaign(args: argparse.Namespace) -> Optional[dict]:
    """Returns ``--out``'s campaign.json, or None when there is none yet."""
    path = Path(args.out) / "campaign.json"
    if not path.exists():
        return None
    try:
        earlier = json.loads(path.read_text())
        for combination in earlier["combinations"] if "combinations" in earlier else [earlier]:
            combination["seeds"] = [int(report["seed"]) for report in combination["reports"]]
    except (ValueError, KeyError, TypeError) as error:
        raise BadInput(f"--resume: {path} is not a campaign.json with its reports ({_one_line(error)})") from None
    return earlier


def _resumed(args: argparse.Namespace, before: dict, record: dict) -> list[dict]:
    """Returns the reports of the earlier campaign.json for this configuration and this
    campaign's seeds; refuses one that ran another Q-matrix, fault set or configuration."""
    path = Path(args.out) / "campaign.json"
    combinations = before.get("combinations", [before])
    matching = [c for c in combinations if c.get("settings", {}) == record["settings"]]
    if not matching:
        return []
    earlier = matching[0]
    # A campaign.json from before --world ran nominal worlds.
    if earlier.get("world", "nominal") != record["world"]:
        raise BadInput(f"--resume: {path} ran {earlier.get('world', 'nominal')} worlds, not {record['world']}; "
                       f"resume it with the same --world or choose a new --out")
    # A campaign.json from before --operator ran without one.
    if earlier.get("operator", "none") != record["operator"]:
        raise BadInput(f"--resume: {path} ran with --operator {earlier.get('operator', 'none')}, not "
                       f"{record['operator']}; resume it with the same --operator or choose a new --out")
    for key in ("faults", "q_matrix_sha256", "config_sha256"):
        if earlier.get(key) != record[key]:
            raise BadInput(f"--resume: {path} ran with another {key.replace('_sha256', ' (sha256)')} "
                           f"than this campaign; resume it with the same inputs or choose a new --out")
    planned = range(args.first_seed, args.first_seed + args.campaign)
    return [report for report, seed in zip(earlier["reports"], earlier["seeds"]) if seed in planned]


def _by_seed(reports: list[dict]) -> list[dict]:
    return sorted(reports, key=lambda report: report["seed"])


def _write_campaign(out: str, summary: dict) -> Path:
    Path(out).mkdir(parents=True, exist_ok=True)
    return atomic_write_text(Path(out) / "campaign.json", json.dumps(summary, indent=2) + "\n")


def _save_interrupted(args: argparse.Namespace, faults: FaultSet, capture: Optional[ReportCapture],
                      interrupt: KeyboardInterrupt) -> None:
    """Writes the report of a single mission cut short: the page up to the last tick
    when a capture saw one, else ``mission.json`` alone."""
    if not args.out:
        return
    name = _signal_name(interrupt)
    summary = {"seed": args.seed, "faults": sorted(faults.enabled), "world": {"kind": args.world}, "success": False,
               "interrupted": name,
               "failure_reason": f"interrupted by {name}"}
    path = capture.write_interrupted(summary, args.out) if capture is not None else None
    if args.ros:  # the executor's report, redrawn with the truth, by run_mission_over_dds
        path = getattr(interrupt, "report_index", None)
    if path is None:
        path = atomic_write_text(Path(args.out) / "mission.json", json.dumps(summary, indent=2) + "\n")
    print(f"wrote {path}")


def _each(observers: list[Callable[[py_trees.behaviour.Behaviour, SimWorld], None]]):
    def on_tick(root: py_trees.behaviour.Behaviour, world: SimWorld) -> None:
        for observer in observers:
            observer(root, world)
    return on_tick


def _bag_path(args: argparse.Namespace) -> Path:
    if args.record:
        return Path(args.record)
    return Path(args.out or ".") / "mission.mcap"


def _dds_mission(q_matrix: np.ndarray, faults: FaultSet, world: str, out: Optional[str],
                 serve: Optional[str] = None, real_time_factor: Optional[float] = None) -> Callable[[int], dict]:
    """Returns seed -> report of a mission over DDS (the Q-matrix goes to a temporary file);
    with ``serve``, the executor serves its live view there; ``real_time_factor`` is
    world_sim's rate (``run_mission_over_dds``'s default when None)."""
    paced = {} if real_time_factor is None else {"real_time_factor": real_time_factor}
    def mission(seed: int) -> dict:
        with tempfile.TemporaryDirectory(prefix="mission_sim_") as folder:
            q_path = save_q_matrix(Path(folder) / "q_matrix.txt", q_matrix)
            run = run_mission_over_dds(seed, q_path, faults, world=world, serve=serve, report_dir=out, **paced)
        if out:
            save_dds_run(run, out)
            if run.report_index is not None:
                print(f"wrote {run.report_index}")
            else:
                print(f"mission_sim: warning: no mission report: {run.report_problem}", file=sys.stderr)
        return run.report.as_dict()
    return mission


def _print_mission(report: dict) -> None:
    print(f"seed {report['seed']}, plan {report['plan']}, faults {', '.join(report['faults']) or 'none'}, "
          f"world {report.get('world', {}).get('kind', 'nominal')}: "
          f"{'success' if report['success'] else 'FAILED'} after {report['sim_seconds']:.1f} sim s "
          f"({report['wall_seconds']:.1f} wall s), {len(report['actions'])} action(s), "
          f"{len(report['recoveries'])} recovery/recoveries, final state {report['final_state']}")
    if report["failure_reason"]:
        print(f"why: {report['failure_reason']}")


if __name__ == "__main__":
    sys.exit(main())
