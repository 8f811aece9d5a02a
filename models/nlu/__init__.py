"""NLU models: scenario dataset, hierarchical RNN, training and evaluation."""
