"""``python -m eo_reference.candidates.numpy_f64``: the numpy float64 candidate speaking the conformance protocol.

Resection cases take the batch fast path (candidates/numpy_f64/batch.py: all of them solved at once);
``--one-by-one`` answers every case separately with the per-case solver of families.py.
"""

import sys

from ..protocol import serve

from .batch import resect_inputs
from .families import FAMILIES

raise SystemExit(serve(FAMILIES, None if "--one-by-one" in sys.argv[1:] else {"resection": resect_inputs}))
