"""Readers for VR-Garment's files in plain Python and numpy (no compiled code)."""
from .recording import Recording, RecordingError, open_recording

__all__ = ["Recording", "RecordingError", "open_recording"]
