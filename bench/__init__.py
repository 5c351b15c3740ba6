"""Benchmarks, run on demand: ``python -m bench`` (see README)."""
