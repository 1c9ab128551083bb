"""Atomic file output for the CLI layer (re-exported from :mod:`humanobs.io`, the lowest layer that
writes files, so that every package shares one implementation)."""

from humanobs.io import atomic_path, write_csv, write_json, write_text, write_with

__all__ = ["atomic_path", "write_csv", "write_json", "write_text", "write_with"]
