"""Implementations under test that speak the conformance protocol; judged by eo_reference.conform."""
