"""``python -m eo_reference.candidates.numpy_f64``: the numpy float64 candidate speaking the conformance protocol."""

from ..protocol import serve

from .families import FAMILIES

raise SystemExit(serve(FAMILIES))
