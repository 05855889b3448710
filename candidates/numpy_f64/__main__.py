"""``python -m eo_reference.candidates.numpy_f64``: the numpy float64 candidate speaking the conformance protocol.

Resection cases take the batch fast path (candidates/numpy_f64/batch.py: all of them solved at once);
``--one-by-one`` answers every case separately with the per-case solver of families.py.
"""

import importlib.util
import sys

if importlib.util.find_spec("numpy") is None:   # one line and status 2, as eo-reference refuses (DESIGN.md, "Error codes and exit statuses")
    sys.stderr.write("error: missing-extra: the numpy candidate needs numpy: pip install 'eo-reference[candidate]'\n")
    raise SystemExit(2)

from ..protocol import serve  # noqa: E402  (after the check above: it imports numpy)

from .batch import resect_inputs  # noqa: E402
from .families import FAMILIES  # noqa: E402

raise SystemExit(serve(FAMILIES, None if "--one-by-one" in sys.argv[1:] else {"resection": resect_inputs}))
