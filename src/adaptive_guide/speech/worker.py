"""The speech node's worker, ROS-free: a thread that takes the queue's next sentence,
synthesises it (espeak-ng) into ``<out>/speech/NNNN.wav``, plays it when a device is there, and
appends one line to ``<out>/speech.jsonl``. The subscriber only calls :meth:`SpeechWorker.offer`
(a lock and a heap push), so synthesis and playback never block the graph's callbacks.

speech.jsonl, one JSON object per spoken sentence: ``sim_time_s`` (the clock when it started),
``priority``, ``text``, ``file`` (relative to the run folder; null when espeak-ng failed),
``duration_s``, ``rms`` (fraction of full scale), ``waited_s`` (arrival to start), ``played``.
"""

from __future__ import annotations

import json
import subprocess
import threading
import time
from collections.abc import Callable
from pathlib import Path

from adaptive_guide.speech.params import SpeechParams
from adaptive_guide.speech.queue import Refusal, Sentence, SpeechQueue
from adaptive_guide.speech.synth import PLAYER, WavStats, synthesize

Log = Callable[[str], None]
Synth = Callable[[SpeechParams, str, Path], WavStats]


class SpeechWorker:
    """Speaks the queue's sentences on its own thread; ``clock()`` is the graph's time [s]."""

    def __init__(
        self,
        p: SpeechParams,
        out_dir: Path,
        clock: Callable[[], float],
        play: bool = False,
        info: Log = print,
        warn: Log = print,
        synth: Synth = synthesize,
        engine_ok: bool = True,
    ):
        self.p, self.out_dir, self.clock, self.play = p, Path(out_dir), clock, play
        self.info, self.warn, self.synth = info, warn, synth
        self.engine_ok = engine_ok  # False: espeak-ng is missing; sentences are logged only
        self.queue = SpeechQueue(p)
        self.lock = threading.Lock()
        self.wake = threading.Event()
        self.stopping = threading.Event()
        self.count = 0  # sentences spoken (the WAV numbers)
        self.refused = 0
        self._player: subprocess.Popen | None = None
        (self.out_dir / "speech").mkdir(parents=True, exist_ok=True)
        self.jsonl = self.out_dir / "speech.jsonl"
        self.thread = threading.Thread(target=self._run, name="speech_worker", daemon=True)

    def start(self) -> None:
        self.thread.start()

    def stop(self, timeout_s: float = 3.0) -> None:
        """Stop the thread (a playing sentence is cut), then write the sentences still waiting
        (an arrival said as the graph stops) into WAVs and speech.jsonl, for up to
        ``timeout_s`` in all (wall)."""
        deadline = time.monotonic() + timeout_s
        self.stopping.set()
        self.wake.set()
        self._stop_player()
        if self.thread.is_alive():
            self.thread.join(timeout_s)
        self.play = False
        while not self.thread.is_alive() and time.monotonic() < deadline:
            with self.lock:
                s = self.queue.pop_waiting(self.clock())
            if s is None:
                break
            self._speak(s)

    def offer(self, raw: object) -> Sentence | Refusal:
        """Queue a /speech/say text (returns at once); a refusal is logged here."""
        now = self.clock()
        with self.lock:
            out = self.queue.offer(raw, now)
            dropped = self.queue.drain_dropped()
        if isinstance(out, Refusal):
            self.refused += 1
            shown = repr(raw)[:80] if isinstance(raw, str) else type(raw).__name__
            self.warn(f"speech: refused {shown}: {out.reason}")
        else:
            if out.priority == "safety":
                self._stop_player()  # a safety sentence cuts in on what is playing
            self.wake.set()
        self._log_dropped(dropped)
        return out

    def _log_dropped(self, dropped: list[tuple[Sentence, str]]) -> None:
        for s, why in dropped:
            self.warn(f"speech: dropped [{s.priority}] {s.text!r}: {why}")

    def step(self) -> Sentence | None:
        """Speak the next due sentence, if any (the thread's body; callable from tests)."""
        now = self.clock()
        with self.lock:
            s = self.queue.pop_due(now)
            dropped = self.queue.drain_dropped()
        self._log_dropped(dropped)
        if s is None:
            return None
        self._speak(s)
        return s

    def _speak(self, s: Sentence) -> None:
        """Synthesise, record (and play) one sentence."""
        self.count += 1
        rel = Path("speech") / f"{self.count:04d}_{s.priority}.wav"
        stats, file = WavStats(0.0, 0.0, 0.0), None
        if self.engine_ok:
            try:
                stats, file = self.synth(self.p, s.text, self.out_dir / rel), str(rel)
            except RuntimeError as e:
                self.warn(f"speech: {s.text!r} not synthesised: {e}")
        start = self.clock()
        with self.lock:
            self.queue.started(s, start, stats.duration_s)
        self._record(s, start, file, stats)
        self.info(f"speech: [{s.priority}] {s.text}")
        if self.play and file is not None:
            self._play(self.out_dir / rel)

    def _record(self, s: Sentence, start_s: float, file: str | None, stats: WavStats) -> None:
        line = {
            "sim_time_s": round(start_s, 3),
            "priority": s.priority,
            "text": s.text,
            "file": file,
            "duration_s": round(stats.duration_s, 3),
            "rms": round(stats.rms, 4),
            "waited_s": round(start_s - s.received_s, 3),
            "played": bool(self.play and file is not None),
        }
        with self.jsonl.open("a") as f:
            f.write(json.dumps(line) + "\n")

    def _play(self, wav: Path) -> None:
        try:
            proc = subprocess.Popen(
                [PLAYER, "-q", str(wav)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
            )
        except OSError as e:
            self.warn(f"speech: cannot play {wav.name}: {e}; WAV files only from now on")
            self.play = False
            return
        self._player = proc
        proc.wait()  # on this thread: the graph's callbacks go on meanwhile
        self._player = None

    def _stop_player(self) -> None:
        proc = self._player
        if proc is not None and proc.poll() is None:
            proc.terminate()

    def _run(self) -> None:
        while not self.stopping.is_set():
            try:
                spoke = self.step()
            except Exception as e:  # never let one sentence end the speech node
                self.warn(f"speech: worker error: {type(e).__name__}: {e}")
                spoke = None
            if spoke is None:
                self.wake.wait(self.p.poll_period_s)
                self.wake.clear()
            else:
                time.sleep(0.0)  # let the callbacks in between two sentences
