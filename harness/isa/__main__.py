"""The per-family subprocess of `ssilvb isa` (harness.isa.measure starts it with the family's environment)."""
import sys

from . import _worker

sys.exit(_worker())
