"""The C engine: the dynamics core's loop in generated C, called chunk by chunk from Python."""

from .binding import run_segment_c
from .library import plan, unsupported_reason

__all__ = ["plan", "run_segment_c", "unsupported_reason"]
