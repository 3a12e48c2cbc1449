"""Helpers shared by several test files (no test imports from another test file)."""
