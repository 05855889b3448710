"""numpy float64 candidate for every golden family (``python -m candidates.numpy_f64``)."""
