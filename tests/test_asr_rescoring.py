"""The default recogniser's own parts, on the real tiny.en model and espeak-ng audio: the
encoder window (the clip's real length, not 30 s), beam n-best lists rescored by the scenario's
trigram LM, the "could you" preference, the corrections, and the quick "stop" path."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from dialogue.asr.audio import RATE
from dialogue.asr.domain_lm import TrigramLM, scenario_lm
from dialogue.asr.engines import words_only
from dialogue.asr.recognizer import Corrector, Recognizer
from dialogue.asr.whisper_ct2 import CT2WhisperEngine, unloop

needs_espeak = pytest.mark.skipif(shutil.which("espeak-ng") is None,
                                  reason="espeak-ng not installed (apt-get install espeak-ng): no visitor audio")


@pytest.fixture(scope="module")
def rec() -> Recognizer:
    """The process-wide recogniser of data/asr.yaml (whisper): loaded once for every module using it."""
    from dialogue.asr.recognizer import default_recognizer
    r = default_recognizer()
    assert r.engine_name == "whisper"
    r.load()
    return r


def test_words_only_is_the_nlus_form():
    assert words_only("I'd like -- to see what's THE health-care, dept.") == "id like to see whats the health care dept"


def test_trigram_lm_prefers_the_scenarios_wording():
    lm = scenario_lm()
    assert lm.logprob("would you mind bringing me to the retail section") > \
        lm.logprob("what do you mind bringing me to the retail section") + 3
    assert lm.logprob("take me to the store") > lm.logprob("take meter this door") + 10
    assert np.isfinite(lm.logprob("zyxwv qqq"))               # unseen words: unlikely, not impossible
    small = TrigramLM.build(["take me to the shop", "take me to the clinic"])
    assert small.logprob("take me to the shop") > small.logprob("shop the to me take")


def test_unloop_and_corrections():
    assert unloop("stop stop stop stop stop") == "stop"
    assert unloop("stop down stop down stop") == "stop down"
    assert unloop("take me to the shop") == "take me to the shop"
    fix = Corrector.load()
    assert fix("will you mind taking me to health care") == "would you mind taking me to healthcare"
    assert fix("what do you mind moving left") == "would you mind moving left"
    assert fix("do you mind moving left") == "do you mind moving left"


def test_encoder_window_is_the_clip_not_30_s(rec):
    eng = rec.engine
    assert isinstance(eng, CT2WhisperEngine)
    one_s = np.zeros(RATE, np.int16)
    assert eng.features(one_s, window_s=3).shape[-1] == 300
    assert eng.features(one_s).shape[-1] == 100 * int(eng.options["window_s"])
    assert eng.features(np.zeros(12 * RATE, np.int16), window_s=3).shape[-1] == 1200
    assert eng.features(np.zeros(40 * RATE, np.int16)).shape[-1] == 3000


def test_polite_variant_moves_up_only_within_the_margin(rec):
    eng = rec.engine
    plain, polite = "can you take me to the shop", "could you take me to the shop"
    assert eng.rank([(plain, -3.0, -0.3), (polite, -3.3, -0.33)])[0][0] == polite
    assert eng.rank([(plain, -3.0, -0.3), (polite, -9.0, -0.9)])[0][0] == plain


@needs_espeak
def test_nbest_rescored_on_real_speech(rec):
    from dialogue.asr.spoken import espeak
    pcm = espeak("would you mind taking me to the retail department", "en-us", 160, 50)
    out = rec.transcribe(pcm)
    assert out["path"] == "full"
    assert out["text"] == "would you mind taking me to the retail department"
    assert out["confidence"] >= rec.min_confidence
    assert out["text"] not in out["alternatives"] and len(set(out["alternatives"])) == len(out["alternatives"])
    hyps, no_speech = rec.engine.nbest(pcm)
    assert len(hyps) >= 2 and 0.0 <= no_speech < 0.5         # a real n-best list, best acoustic first
    assert [h[1] for h in hyps] == sorted((h[1] for h in hyps), reverse=True)


@needs_espeak
def test_quick_stop_path(rec):
    from dialogue.asr.spoken import espeak
    stop = rec.transcribe(espeak("stop", "en-gb", 160, 50))
    assert stop["path"] == "quick" and rec.is_stop_text(stop["text"])
    hello = rec.transcribe(espeak("hello", "en-us", 160, 50))
    assert hello["path"] == "full" and not rec.is_stop_text(hello["text"])
    long = rec.transcribe(espeak("please take me to the shop and then stop there", "en-us", 160, 50))
    assert long["path"] == "full"                           # longer than the quick path's limit


@needs_espeak
def test_short_clip_stop_check_runs_a_bare_beam_on_the_same_encoder_output(rec):
    """A short clip the quick pass did not take for a stop: when the prompted transcript is no
    stop, a second beam without the scenario prompt decides (in babble the prompt pulls "stop"
    towards "lets start"); its transcript is the answer only if it is a stop."""
    from dialogue.asr.spoken import espeak
    pcm, eng = espeak("hello", "en-us", 160, 50), rec.engine
    seen: list[str] = []
    kept = eng.transcribe(pcm, stop_check=lambda t: bool(seen.append(t)))
    assert kept.source == "full" and kept.text == seen[0] and len(seen) == 2   # both beams ran
    assert "bare decoder" in kept.stages_ms and kept.stages_ms["encoder"] > 0
    seen.clear()
    taken = eng.transcribe(pcm, stop_check=lambda t: bool(seen.append(t)) or len(seen) == 2)
    assert taken.source == "bare" and taken.text == seen[1]
    seen.clear()
    first = eng.transcribe(pcm, stop_check=lambda t: bool(seen.append(t)) or True)
    assert first.source == "full" and len(seen) == 1                 # a prompted stop: no second beam


@needs_espeak
def test_the_bare_beam_is_skipped_for_a_prompted_transcript_longer_than_a_stop(rec):
    """`stop.quick.bare_check_max_words`: a short request heard as more words than any stop
    mishearing ("take me to tourism") does not pay the beam without the prompt; CPU time of each
    stage is in the stages too (what an idle machine's wall time nears)."""
    from dialogue.asr.spoken import espeak
    pcm, eng = espeak("take me to tourism", "en-us", 160, 50), rec.engine
    seen: list[str] = []
    long = eng.transcribe(pcm, stop_check=lambda t: bool(seen.append(t)), bare_max_words=3)
    assert len(long.text.split()) > 3 and len(seen) == 1 and "bare decoder" not in long.stages_ms
    assert long.stages_ms["encoder cpu"] > 0 and "decoder cpu" in long.stages_ms
    seen.clear()
    eng.transcribe(pcm, stop_check=lambda t: bool(seen.append(t)), bare_max_words=0)     # 0: always
    assert len(seen) == 2


@needs_espeak
def test_a_short_clip_heard_as_start_or_top_is_a_stop_a_long_one_is_not(rec):
    """`stop.quick.like_words`: babble masks the /s/ or the vowel of "stop" ("lets start", "on top
    of mine"); a clip short enough for the quick pass heard with one of them in at most four words
    is acted on as a stop (what it was heard as stays first in `alternatives`); a longer request
    with "start" in it is not."""
    from dialogue.asr.spoken import espeak
    short = rec.transcribe(espeak("let's start", "en-gb", 190, 50))
    assert short["text"] == "stop" and short["path"] == "stop-like", short
    assert "start" in short["alternatives"][0] and rec.is_stop_text(short["text"])
    long = rec.transcribe(espeak("could we start with the tourism department", "en-us", 160, 50))
    assert long["path"] == "full" and "start" in long["text"] and not rec.is_stop_text(long["text"])
    plain = Recognizer(config={**rec.config, "stop": {**rec.config["stop"],
                                                     "quick": {**rec.quick, "like_words": []}}})
    assert plain.stop_like == set() and not plain._stop_like("lets start", np.zeros(RATE, np.int16))
