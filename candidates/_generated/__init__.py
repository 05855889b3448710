"""numpy twin of reference/_generated, written by derivations/."""
