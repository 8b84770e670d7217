"""Benchmarks behind ``openfmnav bench``; each prints numbers, none is a timed test."""
