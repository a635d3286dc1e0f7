"""The plugin API: what an algorithm is and gets (protocol), how it is found by name (registry) and what `bench
tune` may search (search). Imports only `benchmark.data` and `benchmark.provenance`; algorithms/ imports this."""
