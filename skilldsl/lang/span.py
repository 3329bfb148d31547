"""Source locations (re-exported; the class lives in skilldsl.span)."""

from ..span import Span

__all__ = ["Span"]
