"""Which faults a simulated world injects, and when (drawn from the world's seed).

Fault names: ``grasp_slip`` (a held tube slips out in transport), ``tube_nudge`` (someone
moves a tube mid-mission), ``camera_drop`` and ``camera_delay`` (frames lost, frames
late), ``lidar_spikes`` (spurious short ranges), ``tag_occlusion`` (a marker covered for
a while), ``lighting_change`` (the room gets dimmer or brighter), ``link_latency``
(every sensor record arrives late and every base command acts late, as over a slow
WiFi link or from a loaded host) and ``cliff`` (a drop in the floor that only the
Create 3's cliff sensors see, placed clear of the tubes, the boards and the start). Their parameters live
in the ``faults`` section of ``config/sim.yaml``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bt_executor.sim.config import FaultConfig

FAULT_NAMES: tuple[str, ...] = (
    "grasp_slip",
    "tube_nudge",
    "camera_drop",
    "camera_delay",
    "lidar_spikes",
    "tag_occlusion",
    "lighting_change",
    "link_latency",
    "cliff",
)
# What ``all`` enables: every fault but ``cliff``, which the tree cannot yet get around
# when the drop lies in its way (it only stops at the edge, again and again), so that
# campaigns of ``all`` keep measuring the faults the tree handles.
ALL_FAULTS: tuple[str, ...] = tuple(name for name in FAULT_NAMES if name != "cliff")


@dataclass(frozen=True)
class FaultSet:
    """The set of enabled faults."""

    enabled: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        unknown = sorted(set(self.enabled) - set(FAULT_NAMES))
        if unknown:
            raise ValueError(f"unknown fault {unknown[0]!r}; valid faults: {', '.join(FAULT_NAMES)}, or all "
                             f"(all but cliff), none")

    @classmethod
    def parse(cls, text: str) -> "FaultSet":
        """Reads ``"none"``, ``"all"`` or a comma-separated list of fault names.

        Args:
            text: the fault specification, e.g. ``"grasp_slip,lidar_spikes"``.

        Returns:
            The fault set.

        Raises:
            ValueError: a name is not a fault; the message lists the valid ones.
        """
        names = [part.strip() for part in str(text).split(",") if part.strip()]
        if not names or names == ["none"]:
            return cls()
        if names == ["all"]:
            return cls(frozenset(ALL_FAULTS))
        return cls(frozenset(names))

    def __contains__(self, name: object) -> bool:
        return name in self.enabled

    def __str__(self) -> str:
        if not self.enabled:
            return "none"
        return ",".join(name for name in FAULT_NAMES if name in self.enabled)


@dataclass(frozen=True)
class LightingChange:
    at: float
    gain: float
    tint: tuple[float, float, float]


@dataclass(frozen=True)
class TagOcclusion:
    tag_id: int
    start: float
    end: float


@dataclass(frozen=True)
class FaultSchedule:
    """The timed faults of one world: when they happen and how strongly.

    Per-event faults (grasp slip, frame drops, lidar spikes) are drawn as they occur from
    the same random stream; the enabled flags below say which apply.
    """

    faults: FaultSet
    config: FaultConfig
    nudge_at: float | None
    lighting_change: LightingChange | None
    tag_occlusion: TagOcclusion | None

    @classmethod
    def draw(cls, faults: FaultSet, config: FaultConfig, tag_ids: tuple[int, ...],
             rng: np.random.Generator) -> "FaultSchedule":
        """Draws the timed events of the enabled faults.

        Args:
            faults: the enabled faults.
            config: fault parameters.
            tag_ids: the world's tag ids (one of them gets occluded).
            rng: the world's fault random stream.

        Returns:
            The schedule.
        """
        # Always draw every value so that enabling one fault leaves the others' timing unchanged.
        nudge_at = float(rng.uniform(*config.tube_nudge_at_s))
        light_at = float(rng.uniform(*config.lighting_change_at_s))
        dim = bool(rng.random() < 0.5)
        gain = float(rng.uniform(*(config.lighting_dim_gain if dim else config.lighting_bright_gain)))
        tint = tuple(float(1.0 + rng.uniform(-config.lighting_tint, config.lighting_tint)) for _ in range(3))
        tag = int(tag_ids[int(rng.integers(len(tag_ids)))])
        start = float(rng.uniform(*config.tag_occlusion_at_s))
        duration = float(rng.uniform(*config.tag_occlusion_duration_s))
        return cls(
            faults=faults,
            config=config,
            nudge_at=nudge_at if "tube_nudge" in faults else None,
            lighting_change=LightingChange(light_at, gain, tint) if "lighting_change" in faults else None,
            tag_occlusion=TagOcclusion(tag, start, start + duration) if "tag_occlusion" in faults else None,
        )

    def occluded_tags(self, now: float) -> frozenset[int]:
        """Returns the tags whose marker is covered at time ``now``."""
        occlusion = self.tag_occlusion
        if occlusion is not None and occlusion.start <= now < occlusion.end:
            return frozenset((occlusion.tag_id,))
        return frozenset()
