# Snips NLU engine config (dialogue/nlu/snips_engine.py). The stock English config needs stems,
# word clusters and a top-10000-words gazetteer that `snips-nlu download` would fetch; these
# machines cannot, so those features are left out (lookup parser + log-reg intents + CRF slots
# on n-grams, shapes and entity matches).
unit_name: nlu_engine
intent_parsers_configs:
  - unit_name: lookup_intent_parser
    ignore_stop_words: true
  - unit_name: probabilistic_intent_parser
    slot_filler_config:
      unit_name: crf_slot_filler
      crf_args: {c1: 0.1, c2: 0.1, algorithm: lbfgs}
      tagging_scheme: 1
      data_augmentation_config: {min_utterances: 200, capitalization_ratio: 0.0, add_builtin_entities_examples: false}
      feature_factory_configs:
        - {factory_name: ngram, args: {n: 1, use_stemming: false, common_words_gazetteer_name: null}, offsets: [-2, -1, 0, 1, 2]}
        - {factory_name: ngram, args: {n: 2, use_stemming: false, common_words_gazetteer_name: null}, offsets: [-2, 1]}
        - {factory_name: is_first, args: {}, offsets: [-2, -1, 0]}
        - {factory_name: is_last, args: {}, offsets: [0, 1, 2]}
        - {factory_name: shape_ngram, args: {n: 1}, offsets: [0]}
        - {factory_name: entity_match, args: {use_stemming: false, tagging_scheme_code: 2, entity_filter: {automatically_extensible: false}}, offsets: [-2, -1, 0]}
    intent_classifier_config:
      unit_name: log_reg_intent_classifier
      noise_reweight_factor: 1
      data_augmentation_config:
        min_utterances: 20
        noise_factor: 5
        add_builtin_entities_examples: false
        max_unknown_words: null
        unknown_word_prob: 0.0
        unknown_words_replacement_string: null
      featurizer_config:
        unit_name: featurizer
        pvalue_threshold: 0.4
        added_cooccurrence_feature_ratio: 0.0
        tfidf_vectorizer_config: {unit_name: tfidf_vectorizer, use_stemming: false, word_clusters_name: null}
        cooccurrence_vectorizer_config: {unit_name: cooccurrence_vectorizer, window_size: null, filter_stop_words: true, unknown_words_replacement_string: null, keep_order: true}
# at most this many utterances per act go to snips (the CRF is the slow part)
max_per_act: 1000
