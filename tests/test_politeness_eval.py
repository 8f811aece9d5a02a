"""Training and evaluation code paths on small data (the real code, tiny epochs): the CV runs
and gives sane figures, training without the corpus works, the checkpoint round-trips."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from models.politeness import checkpoint, corpus, corpus_model, cv, dev, embeddings, pipeline, scenario, strategies
from models.politeness import evaluate as pol_evaluate
from models.politeness import train as pol_train
from models.politeness.fit import FitConfig


@pytest.fixture
def small_corpus(shared_data: Path) -> list[corpus.Request]:
    reqs = corpus.load_corpus(shared_data / "stanford-politeness" / "wikipedia.annotated.csv")
    assert len(reqs) == 4353
    rng = np.random.default_rng(1)
    return [reqs[i] for i in sorted(rng.choice(len(reqs), 500, replace=False))]


def test_binary_protocol_is_quartiles(shared_data: Path) -> None:
    reqs = corpus.load_corpus(shared_data / "stanford-politeness" / "wikipedia.annotated.csv")
    lab = corpus.binary_labels(np.array([r.score for r in reqs]))
    assert (lab == 1).sum() == 1089 and (lab == 0).sum() == 1089
    assert all(-1 < r.dop < 1 for r in reqs)


def test_cross_validation_runs_and_beats_chance(small_corpus: list[corpus.Request]) -> None:
    scen = scenario.own_examples()
    setup = cv.CVSetup(small_corpus, scen, k=3, pre=FitConfig(epochs=2), fine=FitConfig(epochs=1), max_scenario=100)
    res = cv.cross_validate(setup, [0])
    assert set(res) == set(cv.LINEAR) | set(cv.MINILM) | set(cv.NEURAL)
    for r in res.values():
        assert 0.0 <= r["accuracy"] <= 1.0 and -1.0 <= r["pearson"] <= 1.0 and r["folds"] == 1
    # strategies alone carry real signal on the corpus (Danescu et al. 2013): far above a coin
    assert res["bow_strategies_lr"]["accuracy"] > 0.6
    assert res["strategies_lr"]["pearson"] > 0.2


def test_evaluate_main_smoke(shared_data: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc = pol_evaluate.main(["--corpus", str(shared_data / "stanford-politeness" / "wikipedia.annotated.csv"),
                            "--subset", "300", "--folds", "3", "--no-neural"])
    out = capsys.readouterr().out
    assert rc == 0 and "bag-of-words LR" in out and "strategies LR" in out


def test_train_without_corpus_writes_a_working_checkpoint(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc = pol_train.main(["--quick", "--quiet", "--corpus", str(tmp_path / "absent.csv"), "--out", str(tmp_path)])
    assert rc == 0
    assert "corpus not found" in capsys.readouterr().out
    pred = checkpoint.load(tmp_path)
    d = pred.dop(["could you please take me to the shop", "", "take me to the shop now"])
    assert d.shape == (3,) and np.all(np.abs(d) <= 1)
    assert pred.manifest["data"]["corpus"]["size"] == 0


def test_thresholds_pick_the_best_split() -> None:
    d = np.array([-0.9, -0.6, -0.1, 0.0, 0.1, 0.7, 0.8])
    gold = np.array([-1, -1, 0, 0, 0, 1, 1])
    t = pipeline.choose_thresholds(d, gold)
    assert pipeline.accuracy(d, gold, t) == 1.0
    assert [t.classify(x) for x in (-1.0, 0.0, 1.0)] == [-1, 0, 1]


def test_strategies_fire_on_their_cues() -> None:
    f = strategies.features
    assert f("Thank you so much!")["gratitude"] == 1
    assert f("Could you please show me the shop?")["counterfactual_modal"] == 1
    assert f("Please show me the shop")["please_start"] == 1
    assert f("ok robot, take me to the shop")["bare_imperative"] == 1
    assert f("could you take me to the shop")["bare_imperative"] == 0
    assert f("take me there now")["urgency"] == 1
    assert f("Sorry to bother you")["apologizing"] == 1
    assert f("")["short"] == 1 and sum(f("").values()) == 1


def test_corpus_model_is_tuned_on_training_items_only(small_corpus: list[corpus.Request]) -> None:
    texts = [r.text for r in small_corpus]
    lab = corpus.binary_labels(np.array([r.score for r in small_corpus]))
    b = np.where(lab >= 0)[0]
    tr, te = b[: len(b) * 2 // 3], b[len(b) * 2 // 3 :]
    s, e = strategies.matrix(texts), embeddings.encode(texts)
    d_tr, d_te, p = corpus_model.fit_predict_tuned([texts[i] for i in tr], lab[tr], s[tr], e[tr],
                                                   [texts[i] for i in te], s[te], e[te])
    assert p.C in corpus_model.GRID_C and p.emb_scale in corpus_model.GRID_EMB
    assert d_tr.shape == (len(tr),) and d_te.shape == (len(te),)
    # MiniLM + n-grams + strategies: well above chance even on ~250 training requests
    assert np.mean((d_te > 0) == (lab[te] == 1)) > 0.65


def test_dev_folds_are_stratified_and_reproducible() -> None:
    labels = [1] * 10 + [0] * 15 + [-1] * 5
    f = dev.fold_ids(labels)
    assert np.array_equal(f, dev.fold_ids(labels))
    for k in range(dev.DEV_FOLDS):
        got = [y for y, g in zip(labels, f) if g == k]
        assert got.count(1) == 2 and got.count(0) == 3 and got.count(-1) == 1


def test_dev_split_is_disjoint_from_heldout_and_natural() -> None:
    train_ex, _ = scenario.train_examples()
    own, _ = dev.split(train_ex)
    assert own and all(e.source == "own" for e in own)
    held = {e.text.lower().strip() for e in scenario.heldout_examples()[0]}
    natural, _ = scenario.natural_examples()
    nat = {e.text.lower().strip() for e in natural}
    dev_texts = {e.text.lower().strip() for e in own}
    assert not dev_texts & held
    # an independently written set shares only stock phrases ("stop", "retail") with ours
    assert all(len(t.split()) <= 4 for t in dev_texts & nat)


def test_shipped_manifest_says_where_thresholds_were_chosen() -> None:
    m = checkpoint.load().manifest
    assert "own hand-written" in m["thresholds"]["chosen_on"] and "not the held-out" in m["thresholds"]["chosen_on"]
    assert m["data"]["scenario_sha256"] and "dev_3class_accuracy" in m["metrics"]
