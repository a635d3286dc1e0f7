"""Reading results: statistics (rliable), the paper's numbers and claims, the report's tables and figures in
markdown and HTML, and the regression gate (compare). Imports `benchmark.results` and below, never
`benchmark.execution`."""
