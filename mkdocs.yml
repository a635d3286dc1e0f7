# The documentation site: `mkdocs build --strict` (tests/test_docs.py builds it offline, as CI does); `mkdocs serve`
# to read it while writing.
site_name: cbirl-bench
site_description: A declarative benchmark of learning from observed expert states
docs_dir: docs
site_dir: site
theme:
  name: material
  font: false  # the system's fonts: nothing is fetched when a page is read offline
  features: [navigation.sections, navigation.top, content.code.copy, search.highlight]
nav:
  - Getting started: index.md
  - Concepts: concepts.md
  - Writing suites: suites.md
  - The command line: cli.md
  - Results and provenance: results.md
  - Long suites and clusters: long-runs.md
  - Reports and the regression gate: reports.md
  - Writing an algorithm:
      - From an empty folder to a report: writing-an-algorithm.md
      - The plugin API: plugin-api.md
  - The algorithms: algorithms.md
  - Reproducing the paper: paper.md
  - CB-IRL findings: findings.md
  - Speed: speed.md
  - Development: development.md
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: ["."]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            members_order: source
            show_signature_annotations: true
            separate_signature: true
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
validation:
  links:
    anchors: warn
    unrecognized_links: warn
