"""Captured frames: the format (read, write, validate) and analytic scenes for tests."""
from .format import Capture, find_captures, load_capture, read_metadata, write_capture

__all__ = ["Capture", "find_captures", "load_capture", "read_metadata", "write_capture"]
