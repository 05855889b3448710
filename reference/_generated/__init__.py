"""Code written by derivations/; never edited by hand."""
