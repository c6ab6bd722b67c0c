"""The exception every flexdyn failure raises."""

from __future__ import annotations

from typing import Optional


class FlexdynError(Exception):
    """A flexdyn error, with the server protocol's fields.

    ``kind`` is a stable machine word (``unknown_name``, ``bad_output``,
    ``invalid_argument``, ``no_derivative``, ``unavailable``, ``non_finite``,
    ``model``, ``linalg``, ``flutter``, ``input``, ``bad_request``, ...);
    ``field`` names the offending argument (``outputs[1]``, ``wrt[0]``,
    ``set.mass.iyy``, ``designs[3].mass.iyy``) or is ``None``.
    """

    def __init__(self, message: str, kind: str = "error", field: Optional[str] = None):
        super().__init__(message, kind, field)
        self.message = message
        self.kind = kind
        self.field = field

    def __str__(self) -> str:
        return self.message
