"""espeak-ng synthesis, the WAV stats and the speech worker (speech/synth.py, worker.py)."""

from __future__ import annotations

import dataclasses
import json
import wave
from pathlib import Path

import numpy as np
import pytest

from adaptive_guide.params import ParamError
from adaptive_guide.speech import SpeechParams
from adaptive_guide.speech.synth import (
    WavStats,
    check_voice,
    espeak_command,
    sound_device_present,
    synthesize,
    wav_stats,
)
from adaptive_guide.speech.worker import SpeechWorker

P = SpeechParams()


def test_espeak_writes_a_loud_wav_of_a_plausible_length(tmp_path):
    st = synthesize(P, "turn left in 2 metres", tmp_path / "a.wav")
    # five words at 150 words per minute: about 2 s, never silent
    assert 0.8 < st.duration_s < 4.0
    assert st.rms > 0.02 and st.peak > 0.2
    faster = synthesize(
        dataclasses.replace(P, rate_wpm=300), "turn left in 2 metres", tmp_path / "b.wav"
    )
    assert faster.duration_s < 0.75 * st.duration_s


def test_text_goes_in_on_stdin_never_as_an_option(tmp_path):
    cmd = espeak_command(P, tmp_path / "x.wav")
    assert cmd[-1] == "--stdin" and "--help" not in cmd
    st = synthesize(P, "--help", tmp_path / "x.wav")  # said, not obeyed
    assert st.rms > 0.02


def test_wav_stats_of_a_known_signal(tmp_path):
    path = tmp_path / "sine.wav"
    t = np.arange(22050) / 22050.0
    x = (0.5 * np.sin(2 * np.pi * 440 * t) * 32767).astype("<i2")
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(22050)
        w.writeframes(x.tobytes())
    st = wav_stats(path)
    assert st.duration_s == pytest.approx(1.0)
    assert st.rms == pytest.approx(0.5 / np.sqrt(2), rel=1e-3)
    assert st.peak == pytest.approx(0.5, rel=1e-3)


def test_unknown_voice_is_a_bad_parameter_with_its_full_name():
    check_voice(P, "/speech")  # en-gb exists
    with pytest.raises(ParamError, match=r"^/speech/language: espeak-ng has no voice 'xx-nowhere'"):
        check_voice(dataclasses.replace(P, language="xx-nowhere"), "/speech")


def test_sound_device_detection(tmp_path):
    assert not sound_device_present(str(tmp_path), env={})
    (tmp_path / "pcmC0D0c").touch()  # a capture device only
    assert not sound_device_present(str(tmp_path), env={})
    (tmp_path / "pcmC0D0p").touch()
    assert sound_device_present(str(tmp_path), env={})
    assert sound_device_present(str(tmp_path / "none"), env={"PULSE_SERVER": "unix:/x"})


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def lines(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines()]


def test_worker_writes_one_wav_and_one_line_per_sentence_safety_first(tmp_path):
    clock = Clock()
    warnings = []
    w = SpeechWorker(P, tmp_path, clock, warn=warnings.append, info=lambda _t: None)
    w.offer("going to the kitchen")
    w.offer("[safety] please take the handle")
    w.offer("")  # refused, logged
    w.offer("a\x00b")
    clock.t = 1.0
    assert w.step().text == "please take the handle"
    assert w.step() is None  # the first is still being said (sim time has not moved)
    clock.t = 10.0
    assert w.step().text == "going to the kitchen"
    rec = lines(tmp_path / "speech.jsonl")
    assert [(r["priority"], r["text"]) for r in rec] == [
        ("safety", "please take the handle"),
        ("info", "going to the kitchen"),
    ]
    assert [r["sim_time_s"] for r in rec] == [1.0, 10.0]
    assert rec[0]["file"] == "speech/0001_safety.wav" and rec[0]["waited_s"] == 1.0
    for r in rec:
        st = wav_stats(tmp_path / r["file"])
        assert st.rms > 0.02 and st.duration_s == pytest.approx(r["duration_s"], abs=1e-3)
    assert w.refused == 2 and sum("refused" in x for x in warnings) == 2
    assert "empty text" in warnings[0] and "U+0000" in warnings[1]


def test_worker_thread_speaks_while_offer_returns_at_once(tmp_path):
    clock = Clock()
    w = SpeechWorker(
        dataclasses.replace(P, poll_period_s=0.01), tmp_path, clock, info=lambda _t: None
    )
    w.start()
    try:
        w.offer("one")
        for _ in range(500):  # wait (bounded) for the worker; not a timing assertion
            if (tmp_path / "speech.jsonl").exists():
                break
            w.stopping.wait(0.01)
    finally:
        w.stop()
    assert [r["text"] for r in lines(tmp_path / "speech.jsonl")] == ["one"]


def test_a_failing_engine_still_records_the_text(tmp_path):
    def broken(_p, _text, _path) -> WavStats:
        raise RuntimeError("espeak-ng exit 1: boom")

    warnings = []
    w = SpeechWorker(P, tmp_path, Clock(), synth=broken, warn=warnings.append, info=lambda _t: None)
    w.offer("[guidance] turn right now")
    assert w.step().text == "turn right now"
    (rec,) = lines(tmp_path / "speech.jsonl")
    assert rec["file"] is None and rec["duration_s"] == 0.0
    assert any("boom" in x for x in warnings)
    quiet = SpeechWorker(P, tmp_path / "q", Clock(), engine_ok=False, info=lambda _t: None)
    quiet.offer("hello")
    quiet.step()
    assert lines(tmp_path / "q" / "speech.jsonl")[0]["file"] is None


def test_stop_writes_the_sentences_still_waiting(tmp_path):
    clock = Clock()
    w = SpeechWorker(P, tmp_path, clock, info=lambda _t: None)
    w.offer("turn right now")
    clock.t = 1.0
    w.step()  # speaking for about 1 s of sim time
    w.offer("you have arrived")  # queued behind it when the graph stops
    w.offer("[guidance] going on")
    clock.t = 1.1
    assert w.step() is None
    w.stop()
    rec = lines(tmp_path / "speech.jsonl")
    assert [r["text"] for r in rec] == ["turn right now", "going on", "you have arrived"]
    assert all(wav_stats(tmp_path / r["file"]).rms > 0.02 for r in rec)
