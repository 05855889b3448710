"""Implementations under test that speak the conformance protocol; judged by reference.conform."""
