"""Politeness model: BiGRU + attention over tokens (+ Danescu et al. 2013 strategies), trained on
the Stanford Politeness Corpus and fine-tuned on the guide scenario. See docs/politeness.md."""
