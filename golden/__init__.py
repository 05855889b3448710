"""Package-data anchor: the golden files of this folder ship as eo_reference.golden_data."""
