"""The benchmark harness (`make bench`): speed and memory, measured and reported with the machine; never a test."""
