"""Speech for the guided person (issue 14), ROS-free: the sentence queue (priorities, rate
limit, staleness), espeak-ng synthesis into WAV files, the worker that speaks them, and the
cues (turns ahead from the global plan, holds, stops, arrival) that nodes/speech_cues turns
into /speech/say sentences. docs/speech.md."""

from adaptive_guide.speech.params import PRIORITIES, SpeechCuesParams, SpeechParams

__all__ = ["PRIORITIES", "SpeechCuesParams", "SpeechParams"]
