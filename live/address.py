"""Where the live view listens: ``HOST:PORT``, or ``PORT`` alone for this computer only."""
from __future__ import annotations

# Only this computer reaches the page unless the user names another address:
# it shows the robot's camera.
DEFAULT_HOST = "127.0.0.1"


def parse_address(text: str, what: str) -> tuple[str, int]:
    """Returns ``(host, port)`` from ``HOST:PORT``, ``[IPv6]:PORT``, ``:PORT`` or ``PORT``.

    Port 0 lets the system pick a free port (the server says which).

    Args:
        text: the address as the user gave it.
        what: the option or parameter it came from, for the error.

    Raises:
        ValueError: naming ``what`` and the forms accepted.
    """
    host, _, port = text.strip().rpartition(":")
    host = host.strip()
    if host.startswith("[") and host.endswith("]"):
        host = host[1:-1]
    if not port.isdigit() or int(port) > 65535 or (":" in host and not text.strip().startswith("[")) \
            or any(c.isspace() for c in host):
        raise ValueError(f"{what} must be HOST:PORT or PORT with a port of 0 to 65535 (0: any free port), "
                         f"got {text!r}")
    return host or DEFAULT_HOST, int(port)
