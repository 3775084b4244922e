"""Benchmark harness for bary-comp (see benchmarks/README.md)."""
