# Fusion of the hierarchical RNN and Snips NLU (dialogue/nlu/fusion.py, docs/nlu.md).
# Both sources' act probabilities are first temperature-calibrated (temperatures are fitted by
# `python -m models.nlu.train` on a calibration split and stored in models/checkpoints/nlu).
low_confidence: 0.5     # both calibrated confidences below this -> OutOfScope
# the RNN's slot value (its value layer's probability, "none" being one of the values) is used only
# at or above this, or when Snips found a span of the slot: no invented rooms ("take me somewhere")
rnn_value_threshold: 0.9
# confidence x (known words + 1) / (words + 1): words neither model saw in training (gibberish,
# "zorp blargh") are no evidence for any act, so garbage gets a low confidence (docs/nlu.md)
unknown_word_discount: true
# when the two sources agree on an act but give different slot values, whose value wins
slot_preference: [snips, rnn]
# the NLU understands English: text whose letters are mostly outside the Latin alphabet is OutOfScope
min_latin_letter_share: 0.5
# longer input is OutOfScope: nobody asks a guide robot for something in 500+ characters
max_chars: 500
