"""stop_request.StopRequest: a signal only sets the flag (the node's loop shuts rospy down
outside any publish); the first signal is kept; the previous handlers come back."""

from __future__ import annotations

import os
import signal

from adaptive_guide.stop_request import StopRequest


def test_a_signal_sets_the_flag_and_nothing_else():
    before = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    stop = StopRequest()
    try:
        assert not stop.requested and stop.reason() == ""
        os.kill(os.getpid(), signal.SIGINT)  # no KeyboardInterrupt: the handler only records
        assert stop.requested and stop.signum == signal.SIGINT
        os.kill(os.getpid(), signal.SIGTERM)  # and the process is not terminated either
        assert stop.reason() == "SIGINT received"  # the first one
    finally:
        stop.restore()
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before


def test_on_stop_runs_once_in_the_watcher_thread_not_in_the_handler():
    import threading

    calls: list[tuple[str, str]] = []
    done = threading.Event()

    def on_stop(reason: str) -> None:
        calls.append((reason, threading.current_thread().name))
        done.set()

    stop = StopRequest(on_stop=on_stop)
    try:
        os.kill(os.getpid(), signal.SIGTERM)
        os.kill(os.getpid(), signal.SIGINT)
        assert done.wait(2.0)
    finally:
        stop.restore()
    assert len(calls) == 1 and calls[0][0] == "SIGTERM received"
    assert calls[0][1] != threading.main_thread().name  # rospy's shutdown off the main thread
