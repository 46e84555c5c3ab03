"""Evaluation metrics: BLEU of generated motion sequences, and what later issues add."""
