"""What stops a campaign short of its missions' own outcomes, whatever runs them."""
from __future__ import annotations


class CampaignTaskError(RuntimeError):
    """A mission could not be run to its end: its worker died more often than the retries
    allow (a local process or a Ray task), or the mission raised on a worker."""


class BackendUnavailable(RuntimeError):
    """The backend cannot start or be reached (no Ray cluster at the address given)."""


class MissionCrashed(CampaignTaskError):
    """A mission raised: a defect of the executor or the simulator, named by its seed
    (the exception it raised is the ``__cause__``).

    Args:
        seed: the mission's seed.
        error: what it raised.
    """

    def __init__(self, seed: int, error: BaseException) -> None:
        super().__init__(f"the mission of seed {seed} stopped with {type(error).__name__}: {error}")
        self.seed = seed
