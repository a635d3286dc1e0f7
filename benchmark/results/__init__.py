"""What is stored and whether it is current: the results folder (store), code accepted as equivalent
(equivalence) and the committed reports' folders (shipped). Imports `benchmark.suites` and below."""
