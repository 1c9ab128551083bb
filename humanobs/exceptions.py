"""Exceptions of the humanobs package.

Every error a user can cause with bad input is a :class:`HumanobsError` (a ``ValueError``) whose
message
names the file (and row, where there is one), the bad value and what would be valid. The batch
layer turns
these into ``status=error`` rows; anything else is a bug.
"""


class HumanobsError(ValueError):
    """Root of all humanobs errors."""


class ManifestError(HumanobsError):
    """The manifest CSV as a whole is unusable (missing file, missing required column)."""


class TrialSpecError(HumanobsError):
    """One manifest row is invalid (bad number, unknown shape, missing file...)."""


class VideoError(HumanobsError):
    """A video is missing, unreadable, corrupt or empty."""


class MarkerSetError(HumanobsError):
    """A marker-set file is malformed."""


class MarkerInitError(HumanobsError):
    """A ``markers_init`` file is missing or malformed, or automatic identification failed."""


class TrackingError(HumanobsError):
    """Tracking could not proceed (e.g. a marker never found near its initial position)."""
