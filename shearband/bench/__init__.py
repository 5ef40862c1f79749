"""Benchmark programs behind ``shearband bench ...`` (scripts, not timed tests)."""
