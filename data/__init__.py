"""Shipped example inputs: marker sets and hand presets (TOML)."""
