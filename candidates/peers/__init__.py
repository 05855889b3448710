"""Adapters that let peer libraries speak the conformance protocol (optional extras: scipy, transforms3d, opencv).

Frames are converted explicitly; where a peer's convention cannot express a registry entry the
adapter refuses with ``unsupported-convention`` rather than guess.
"""
