"""Package-data anchor: the worked examples of this folder ship as eo_reference.example_data."""
