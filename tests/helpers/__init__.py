"""Helpers shared by the test packages (one place each)."""
