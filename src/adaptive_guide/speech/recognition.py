"""Spoken destinations with Debian's pocketsphinx (issue 14 item 5), ROS-free; off by default.

A JSGF grammar made from the place names ("office_north_west" is said "office north west",
optionally after "go to", "take me to" or "the") restricts pocketsphinx's search to the
places; :class:`PlaceRecognizer` decodes 16 kHz mono 16-bit audio into a place name or None.
Measured on espeak-ng's own voices (bench/bench_speech_recognition.py, docs/speech.md): about
3 of 4 phrases right on Willow's ten places, which is too poor to drive the robot, so no node
listens to a microphone yet.

Packages: python3-pocketsphinx (the 0.1.15 ``Decoder`` API) and pocketsphinx-en-us (the US
English acoustic model and CMU dictionary in /usr/share/pocketsphinx/model/en-us).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from pathlib import Path

import numpy as np

MODEL_DIR = Path("/usr/share/pocketsphinx/model/en-us")
RATE_HZ = 16000  # the acoustic model's sample rate
PREFIXES = ("go to", "take me to", "the")


def spoken_name(place: str) -> str:
    """A place's name as it is said: lower case, words split at "_", "-" and blanks."""
    return " ".join(w for w in re.split(r"[_\s\-]+", place.lower()) if w)


def load_words(dict_path: Path) -> set[str]:
    """The words of a CMU pronouncing dictionary (variants "word(2)" folded)."""
    words = set()
    with open(dict_path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if line.strip():
                words.add(line.split()[0].split("(")[0])
    return words


def grammar(places: Iterable[str], words: set[str]) -> tuple[str, dict[str, str], list[str]]:
    """The JSGF grammar of the places, the spoken form -> place map, and the places left out
    because a word of theirs is not in the dictionary (pocketsphinx cannot say them)."""
    spoken, left_out = {}, []
    for p in places:
        s = spoken_name(p)
        if s and all(w in words for w in s.split()):
            spoken[s] = p
        else:
            left_out.append(p)
    if not spoken:
        raise ValueError("no place name made of dictionary words")
    alts = " | ".join(f"({s})" for s in sorted(spoken))
    pre = " | ".join(PREFIXES)
    text = f"#JSGF V1.0;\ngrammar places;\npublic <place> = [{pre}] [the] ( {alts} );\n"
    return text, spoken, left_out


def to_16k(samples: np.ndarray, rate_hz: int, pad_s: float = 0.3) -> np.ndarray:
    """int16 mono audio at ``rate_hz`` as int16 at 16 kHz, with ``pad_s`` of silence on
    both sides (the decoder's end-pointing wants silence around the words)."""
    from scipy.signal import resample_poly

    x = np.asarray(samples, dtype=float)
    if rate_hz != RATE_HZ:
        g = np.gcd(int(rate_hz), RATE_HZ)
        x = resample_poly(x, RATE_HZ // g, int(rate_hz) // g)
    pad = np.zeros(int(pad_s * RATE_HZ))
    return np.clip(np.concatenate([pad, x, pad]), -32768, 32767).astype("<i2")


class PlaceRecognizer:
    """pocketsphinx restricted to the place names."""

    def __init__(self, places: Iterable[str], model_dir: Path = MODEL_DIR):
        from pocketsphinx import Decoder  # Debian's python3-pocketsphinx

        dict_path = model_dir / "cmudict-en-us.dict"
        self.grammar, self.spoken, self.left_out = grammar(places, load_words(dict_path))
        cfg = Decoder.default_config()
        cfg.set_string("-hmm", str(model_dir / "en-us"))
        cfg.set_string("-dict", str(dict_path))
        cfg.set_string("-logfn", "/dev/null")  # its progress lines would flood the log
        self.decoder = Decoder(cfg)
        self.decoder.set_jsgf_string("places", self.grammar)
        self.decoder.set_search("places")

    def hypothesis(self, samples_16k: np.ndarray) -> str:
        """The words heard in 16 kHz int16 audio ("" when the grammar matched nothing)."""
        d = self.decoder
        d.start_utt()
        d.process_raw(np.asarray(samples_16k, dtype="<i2").tobytes(), False, True)
        d.end_utt()
        h = d.hyp()
        return h.hypstr if h is not None else ""

    def place(self, samples_16k: np.ndarray) -> str | None:
        """The place said, or None."""
        heard = self.hypothesis(samples_16k)
        for s in sorted(self.spoken, key=len, reverse=True):  # the longest name that ends it
            if heard == s or heard.endswith(" " + s):
                return self.spoken[s]
        return None
