# Speech (issue 14; docs/speech.md): /speech/say -> espeak-ng -> WAV files + speech.jsonl
# (+ playback with a sound device). "[safety] text" / "[guidance] text" / "[info] text" set a
# sentence's priority; a plain text has default_priority.
language: en-gb          # espeak-ng voice (espeak-ng --voices); a missing one stops the node
voice_variant: ""        # espeak-ng variant (m3, f2, ...), "" = the voice's own
rate_wpm: 150            # words per minute: slower than espeak-ng's 175 for a walking listener
pitch: 50
amplitude: 100
default_priority: info   # plain texts (the destination node's sentences)
max_chars: 300           # longer: refused (a sentence, not a text)
max_queue: 16
min_gap_s: 0.3           # silence between two sentences
max_per_minute: 20       # rate limit on starts per 60 s; safety sentences neither count nor wait
max_age_safety_s: 3.0    # not started this long after arriving: stale, dropped
max_age_guidance_s: 4.0  # "turn left in 2 metres" is 4-8 s of walking ahead
max_age_info_s: 15.0
playback: auto           # auto (play when a sound device is found) | on | off
output_dir: ""           # the bringup sets the run folder; "" = $ROS_LOG_DIR/speech
synth_timeout_s: 10.0
poll_period_s: 0.05      # the worker looks at the queue this often (wall clock)
