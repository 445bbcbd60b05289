"""What stops a campaign short of its missions' own outcomes, whatever runs them."""
from __future__ import annotations


class CampaignTaskError(RuntimeError):
    """A mission could not be run to its end: its worker died more often than the retries
    allow (a local process or a Ray task), or the mission raised on a worker."""


class BackendUnavailable(RuntimeError):
    """The backend cannot start or be reached (no Ray cluster at the address given)."""
