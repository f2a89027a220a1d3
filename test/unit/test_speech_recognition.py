"""Spoken destinations (speech/recognition.py): the grammar from the place names, and
pocketsphinx on espeak-ng phrases (the en-us voice at 140 wpm, which bench/
bench_speech_recognition.py finds right on 19 of Willow's 20 phrases)."""

from __future__ import annotations

import wave

import numpy as np
import pytest

from adaptive_guide.speech import SpeechParams
from adaptive_guide.speech.recognition import (
    MODEL_DIR,
    PlaceRecognizer,
    grammar,
    load_words,
    spoken_name,
    to_16k,
)
from adaptive_guide.speech.synth import synthesize

PLACES = ["hall_east", "lab_west", "office_north_west", "office_south_west", "Zyxqv Hall"]


def test_spoken_names_and_grammar_leave_out_words_not_in_the_dictionary():
    assert spoken_name("office_north-west  B") == "office north west b"
    text, spoken, left_out = grammar(PLACES, load_words(MODEL_DIR / "cmudict-en-us.dict"))
    assert left_out == ["Zyxqv Hall"]
    assert spoken["office north west"] == "office_north_west"
    assert "(hall east) | (lab west)" in text and "[go to | take me to | the]" in text
    with pytest.raises(ValueError, match="no place name"):
        grammar(["Zyxqv"], {"hall"})


def test_to_16k_resamples_and_pads():
    x = (np.sin(np.arange(22050) * 0.1) * 1000).astype("<i2")  # 1 s at 22050 Hz
    y = to_16k(x, 22050, pad_s=0.3)
    assert y.dtype == np.dtype("<i2") and len(y) == 16000 + 2 * 4800
    assert np.all(y[:4800] == 0) and np.abs(y[4800:-4800]).max() > 900


@pytest.fixture(scope="module")
def rec():
    return PlaceRecognizer(PLACES)


def say(tmp_path, text: str) -> np.ndarray:
    wav = tmp_path / "p.wav"
    synthesize(SpeechParams(language="en-us", rate_wpm=140), text, wav)
    with wave.open(str(wav), "rb") as w:
        x, rate = np.frombuffer(w.readframes(w.getnframes()), "<i2"), w.getframerate()
    return to_16k(x, rate)


@pytest.mark.parametrize(
    "phrase, place",
    [
        ("hall east", "hall_east"),
        ("take me to the lab west", "lab_west"),
        ("office south west", "office_south_west"),
        ("take me to the office north west", "office_north_west"),
    ],
)
def test_espeak_phrases_are_recognised_as_their_place(rec, tmp_path, phrase, place):
    assert rec.place(say(tmp_path, phrase)) == place


def test_silence_is_no_place(rec):
    assert rec.place(np.zeros(16000, "<i2")) is None
