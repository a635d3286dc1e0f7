"""Domains and demonstrations: the envs with their fixed horizons and references, the expert datasets, the experts
that make them, and their Minari form. Imports only `benchmark.provenance`."""
