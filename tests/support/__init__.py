"""Test support code (live server on loopback, etc.) shared by the test modules."""
