"""The documented import path of the C library's handle: a re-export of :mod:`modelgen.binding`.

``from modelgen.binding import Controller`` keeps working; new code imports
``modelgen.binding``. The C library itself is the top-level ``runtime/`` folder.
"""

from modelgen.binding import Controller, fill_params, library_for

__all__ = ["Controller", "fill_params", "library_for"]
