"""``python -m candidates.numpy_f64``: the numpy float64 candidate speaking the conformance protocol."""

from candidates.protocol import serve

from .families import FAMILIES

raise SystemExit(serve(FAMILIES))
