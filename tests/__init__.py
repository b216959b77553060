"""Test suites of nnvsic (a package, so that ``tests.tolerances`` imports alike everywhere)."""
