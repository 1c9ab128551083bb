"""Synthetic recordings with ground truth (the project's own test and demo data)."""
