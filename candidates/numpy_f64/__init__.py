"""numpy float64 candidate for every golden family (``python -m eo_reference.candidates.numpy_f64``)."""
