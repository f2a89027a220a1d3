"""SIGINT / SIGTERM as a flag for a node whose main thread publishes, ROS-free.

rospy's own handler runs its whole shutdown inside the signal handler, on the main thread,
wherever that thread was interrupted. A node that publishes from its main loop (nodes/emulator,
at real-time factor 0 it publishes almost all the time) is often inside
``QueuedConnection.write_data`` then, holding that connection's lock, and the shutdown's
``_closed_connection_callback`` waits for the same lock: the node hangs for good (seen: an
emulator left running after `roslaunch` had stopped, py-spy showing the main thread there).
Such a node calls ``rospy.init_node(..., disable_signals=True)``, installs :class:`StopRequest`,
checks :attr:`StopRequest.requested` in its loop and shuts rospy down itself, outside a
publish.
"""

from __future__ import annotations

import signal
from collections.abc import Sequence


class StopRequest:
    """Install handlers for ``signals`` that only record the signal (nothing else runs in the
    handler); :meth:`restore` puts the previous handlers back."""

    def __init__(self, signals: Sequence[int] = (signal.SIGINT, signal.SIGTERM)):
        self.signum: int | None = None  # the first signal received
        self._previous = {s: signal.signal(s, self._on_signal) for s in signals}

    def _on_signal(self, signum: int, _frame) -> None:
        if self.signum is None:
            self.signum = signum

    @property
    def requested(self) -> bool:
        return self.signum is not None

    def reason(self) -> str:
        """The shutdown reason for rospy.signal_shutdown (empty while none was requested)."""
        return "" if self.signum is None else f"{signal.Signals(self.signum).name} received"

    def restore(self) -> None:
        for s, handler in self._previous.items():
            signal.signal(s, handler)
