"""Spoken destinations (issue 14 item 5): pocketsphinx with a grammar of the place names
(adaptive_guide.speech.recognition) on phrases synthesised by espeak-ng, and espeak-ng's own
synthesis time per sentence.

The places are Willow's ten (config/maps/willow-full-0.05.places.yaml); each is said bare and
as "take me to the <place>", by four espeak-ng voices (en-gb, en-us, en-gb+m3, en-us+f2) at
140 and 175 words per minute: 160 phrases. Figures: the share recognised as the right place,
the share heard as another place (the dangerous error), the share with no place (refused),
per voice too, and the decode and synthesis times. Prints JSON lines (INTERFACES.md).
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
import wave
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from adaptive_guide.speech import SpeechParams  # noqa: E402
from adaptive_guide.speech.recognition import PlaceRecognizer, spoken_name, to_16k  # noqa: E402
from adaptive_guide.speech.synth import synthesize  # noqa: E402

BENCH = "speech_recognition"
PLACES = ROOT / "config" / "maps" / "willow-full-0.05.places.yaml"
VOICES = (("en-gb", ""), ("en-us", ""), ("en-gb", "m3"), ("en-us", "f2"))
RATES_WPM = (140, 175)


def emit(metric: str, value: float, unit: str) -> None:
    print(json.dumps({"bench": BENCH, "metric": metric, "value": value, "unit": unit}))


def read_wav(path: Path) -> tuple[np.ndarray, int]:
    with wave.open(str(path), "rb") as w:
        return np.frombuffer(w.readframes(w.getnframes()), "<i2"), w.getframerate()


def main() -> None:
    places = list(yaml.safe_load(PLACES.read_text()))
    rec = PlaceRecognizer(places)
    counts = {"right": 0, "wrong": 0, "none": 0}
    per_voice: dict[str, list[int]] = {}
    synth_s, decode_s = [], []
    with tempfile.TemporaryDirectory() as tmp:
        wav = Path(tmp) / "phrase.wav"
        for lang, variant in VOICES:
            voice = lang + (f"+{variant}" if variant else "")
            for rate in RATES_WPM:
                p = SpeechParams(language=lang, voice_variant=variant, rate_wpm=rate)
                for place in places:
                    for phrase in (spoken_name(place), f"take me to the {spoken_name(place)}"):
                        t0 = time.perf_counter()
                        synthesize(p, phrase, wav)
                        synth_s.append(time.perf_counter() - t0)
                        x, rate_hz = read_wav(wav)
                        t0 = time.perf_counter()
                        got = rec.place(to_16k(x, rate_hz))
                        decode_s.append(time.perf_counter() - t0)
                        kind = "right" if got == place else ("none" if got is None else "wrong")
                        counts[kind] += 1
                        per_voice.setdefault(voice, []).append(kind == "right")
                        print(f"{voice} {rate} {phrase!r} -> {got}", file=sys.stderr)
    n = sum(counts.values())
    emit("phrases", n, "count")
    emit("accuracy", counts["right"] / n, "fraction")
    emit("wrong_place", counts["wrong"] / n, "fraction")
    emit("no_place", counts["none"] / n, "fraction")
    for voice, hits in per_voice.items():
        emit(
            f"accuracy_{voice.replace('+', '_').replace('-', '_')}",
            float(np.mean(hits)),
            "fraction",
        )
    emit("decode_median_s", float(np.median(decode_s)), "s")
    emit("synth_median_s", float(np.median(synth_s)), "s")


if __name__ == "__main__":
    main()
