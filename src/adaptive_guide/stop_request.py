"""SIGINT / SIGTERM for rospy nodes without rospy's own signal handler, ROS-free.

rospy's handler runs its whole shutdown inside the signal handler, on the main thread,
wherever that thread was interrupted. If the main thread held a rospy lock at that moment, the
shutdown waits for the same lock, for good. Seen here, each time as a node left running after
roslaunch had stopped (py-spy showed the main thread there):

* nodes/emulator publishes from its main loop: interrupted inside
  ``QueuedConnection.write_data`` (holding the connection's lock), the shutdown's
  ``_closed_connection_callback`` waited for it;
* goal_sender, stopped while starting: interrupted inside a master call of
  ``rospy.Subscriber`` (holding ``_LockedServerProxy``'s lock), the shutdown's unregistration
  waited for it (obstacle_avoidance and the emulator were left by such stops too, not
  inspected).

So a node calls ``rospy.init_node(..., disable_signals=True)`` and installs
:class:`StopRequest` with ``on_stop=rospy.signal_shutdown``: the handler only records the
signal and sets an event; a watcher thread, started beforehand, then shuts rospy down. From
another thread the shutdown only waits for the main thread to leave the lock, as any two
threads do (ros/node_init.py).
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Sequence


class StopRequest:
    """Install handlers for ``signals`` that record the first signal and wake a watcher thread,
    which calls ``on_stop(reason)`` once (nothing else runs in the handler); :meth:`restore`
    puts the previous handlers back."""

    def __init__(
        self,
        signals: Sequence[int] = (signal.SIGINT, signal.SIGTERM),
        on_stop: Callable[[str], None] | None = None,
    ):
        self.signum: int | None = None  # the first signal received
        self._event = threading.Event()
        if on_stop is not None:  # started now: a thread started inside a handler could block
            threading.Thread(target=self._watch, args=(on_stop,), daemon=True).start()
        self._previous = {s: signal.signal(s, self._on_signal) for s in signals}

    def _on_signal(self, signum: int, _frame) -> None:
        if self.signum is None:
            self.signum = signum
        self._event.set()

    def _watch(self, on_stop: Callable[[str], None]) -> None:
        self._event.wait()
        on_stop(self.reason())

    @property
    def requested(self) -> bool:
        return self.signum is not None

    def reason(self) -> str:
        """The shutdown reason (empty while none was requested)."""
        return "" if self.signum is None else f"{signal.Signals(self.signum).name} received"

    def restore(self) -> None:
        for s, handler in self._previous.items():
            signal.signal(s, handler)
