"""espeak-ng synthesis into WAV files, their loudness, and the sound device, ROS-free.

espeak-ng (Debian package ``espeak-ng``) writes a 22050 Hz mono 16-bit WAV with ``-w``; the
text goes in on stdin (``--stdin``), never on the command line, so that a text starting with
"-" is not read as an option. Playback uses sox's ``play`` (package ``sox``) when a sound
device is found: an ALSA playback device in /dev/snd or a PulseAudio/PipeWire socket.
"""

from __future__ import annotations

import glob
import os
import shutil
import subprocess
import wave
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from adaptive_guide.params import ParamError
from adaptive_guide.speech.params import SpeechParams

ESPEAK = "espeak-ng"
PLAYER = "play"  # sox


@dataclass(frozen=True)
class WavStats:
    """A WAV file's length [s] and loudness: RMS and peak as fractions of full scale."""

    duration_s: float
    rms: float
    peak: float


def espeak_command(p: SpeechParams, wav_path: Path) -> list[str]:
    """espeak-ng's arguments for one sentence read from stdin into ``wav_path``."""
    voice = p.language + (f"+{p.voice_variant}" if p.voice_variant else "")
    return [
        ESPEAK,
        "-v",
        voice,
        "-s",
        str(p.rate_wpm),
        "-p",
        str(p.pitch),
        "-a",
        str(p.amplitude),
        "-w",
        str(wav_path),
        "--stdin",
    ]


def espeak_available() -> bool:
    """espeak-ng on PATH."""
    return shutil.which(ESPEAK) is not None


def check_voice(p: SpeechParams, namespace: str) -> None:
    """Raise ParamError naming ``<namespace>/language`` when espeak-ng has no such voice.

    espeak-ng accepts an unknown voice silently (it falls back to its default), so the list of
    ``espeak-ng --voices`` is read: a language code or file name must be in it.
    """
    out = subprocess.run(
        [ESPEAK, "--voices"], capture_output=True, text=True, timeout=10.0, check=False
    ).stdout
    names = set()
    for line in out.splitlines()[1:]:  # Pty Language Age/Gender VoiceName File Other
        cols = line.split()
        if len(cols) >= 5:
            names.update({cols[1], cols[4], cols[4].rsplit("/", 1)[-1]})
    if p.language not in names:
        close = sorted(n for n in names if n.split("-")[0] == p.language.split("-")[0])
        raise ParamError(
            f"{namespace.rstrip('/')}/language: espeak-ng has no voice {p.language!r}"
            + (f" (close: {', '.join(close[:8])})" if close else "")
        )


def synthesize(p: SpeechParams, text: str, wav_path: Path) -> WavStats:
    """Say ``text`` into ``wav_path``; its stats. Raises RuntimeError when espeak-ng fails or
    takes longer than ``synth_timeout_s``, or writes no audio."""
    wav_path.parent.mkdir(parents=True, exist_ok=True)
    try:
        r = subprocess.run(
            espeak_command(p, wav_path),
            input=text,
            capture_output=True,
            text=True,
            timeout=p.synth_timeout_s,
            check=False,
            # its own process group: the Ctrl-C that stops the graph (sent to the node's
            # group) must not kill the last sentence, often the arrival, half written
            start_new_session=True,
        )
    except (OSError, subprocess.TimeoutExpired) as e:
        raise RuntimeError(f"espeak-ng failed: {e}") from e
    if r.returncode != 0 or not wav_path.exists():
        raise RuntimeError(f"espeak-ng exit {r.returncode}: {r.stderr.strip()[:200]}")
    stats = wav_stats(wav_path)
    if stats.duration_s <= 0.0:
        raise RuntimeError(f"espeak-ng wrote no audio into {wav_path.name}")
    return stats


def wav_stats(path: Path) -> WavStats:
    """Length [s], RMS and peak (fractions of full scale) of a 16-bit PCM WAV file."""
    with wave.open(str(path), "rb") as w:
        n, rate, width = w.getnframes(), w.getframerate(), w.getsampwidth()
        raw = w.readframes(n)
    if width != 2 or rate <= 0:
        raise RuntimeError(f"{path.name}: {8 * width}-bit at {rate} Hz, expected 16-bit PCM")
    x = np.frombuffer(raw, dtype="<i2").astype(float) / 32768.0
    if x.size == 0:
        return WavStats(0.0, 0.0, 0.0)
    # n counts frames: the length is per frame whatever the channels
    return WavStats(n / rate, float(np.sqrt(np.mean(x**2))), float(np.max(np.abs(x))))


def sound_device_present(dev_snd: str = "/dev/snd", env: dict | None = None) -> bool:
    """An ALSA playback device (``pcmC*D*p``) or a PulseAudio/PipeWire server to play into."""
    env = os.environ if env is None else env
    if glob.glob(os.path.join(dev_snd, "pcmC*D*p")):
        return True
    if env.get("PULSE_SERVER"):
        return True
    runtime = env.get("XDG_RUNTIME_DIR")
    return bool(runtime) and (
        os.path.exists(os.path.join(runtime, "pulse", "native"))
        or os.path.exists(os.path.join(runtime, "pipewire-0"))
    )


def playback_enabled(p: SpeechParams) -> tuple[bool, str]:
    """Whether to play the WAVs, and why (for the node's start-up log line)."""
    if p.playback == "off":
        return False, "playback off (config)"
    player = shutil.which(PLAYER) is not None
    device = sound_device_present()
    if p.playback == "on" and player:
        return True, "playback on (config)"
    if not player:
        return False, f"no {PLAYER} (sox) on PATH: WAV files only"
    if not device:
        return False, "no sound device found: WAV files only"
    return True, "sound device found: playing"
