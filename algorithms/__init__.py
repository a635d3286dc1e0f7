"""Algorithm plugins of cbirl-bench, one method per module (cbirl/ a package), each registering its classes with
`benchmark.plugin.registry.register` and listed in that module's `BUILTIN` table; common/ holds the learner glue
they share. Imports only `benchmark.plugin`, `benchmark.data` and `benchmark.provenance`.
"""
