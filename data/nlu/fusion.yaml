# Fusion of the hierarchical RNN and Snips NLU (dialogue/nlu/fusion.py, docs/nlu.md).
# Both sources' act probabilities are first temperature-calibrated (temperatures are fitted by
# `python -m models.nlu.train` on a calibration split and stored in models/checkpoints/nlu).
low_confidence: 0.5     # both calibrated confidences below this -> OutOfScope
# when the two sources agree on an act but give different slot values, whose value wins
slot_preference: [snips, rnn]
# the NLU understands English: text whose letters are mostly outside the Latin alphabet is OutOfScope
min_latin_letter_share: 0.5
# longer input is OutOfScope: nobody asks a guide robot for something in 500+ characters
max_chars: 500
