"""Offline learners on recorded demonstrations (sklearn-style: fit, then generate / predict)."""
