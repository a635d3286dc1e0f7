"""cbirl-bench, in the order a suite flows through it (each stage imports only the stages above it in this list):

    provenance   which code, packages and machine made a result (every stage records it)
    data/        domains and expert demonstrations
    plugin/      the plugin API: Algorithm, TrainingContext, the registry, search spaces
    suites/      the suite language: YAML -> Suite -> Jobs
    results/     the results folder and whether its rows are current
    execution/   scheduler, executors, the harness and the algorithm's own process
    reporting/   statistics, claims, markdown and HTML reports, the regression gate
    cli          the command line, on top of everything

tests/test_layers.py fails when a module imports one of a later stage.
"""
