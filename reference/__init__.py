"""eo-reference: the verified numeric reference for the exterior orientation of single images.

The oracle: pure functions over mpmath numbers, no binary floats on the path from decimal
input text to certified decimal output text (see DESIGN.md, "Precision policy", and
eo_reference.precision).  The design is DESIGN.md; the two sources it implements, SOURCES.md.
"""

__version__ = "0.1.0"
