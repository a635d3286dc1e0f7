"""The suite language: YAML -> validated Suite -> Jobs (spec, grid, validation) and a suite's expected cost; the
built-in suites are the YAML files beside it. Imports `benchmark.plugin`, `benchmark.data` and below."""
