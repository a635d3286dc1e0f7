# Tests (the README's test command, via .ci/run) and the report job: the smoke suite, its rendered report uploaded
# as an artifact, and the regression gate against the committed smoke baseline (tox -e report).
name: ci
on: [push, pull_request]
env:
  PIP_EXTRA_INDEX_URL: https://download.pytorch.org/whl/cpu  # torch==2.13.0 resolves to the CPU build, not CUDA

jobs:
  tests:
    runs-on: ubuntu-latest
    container: debian:12  # Debian's chromium for the browser test (Ubuntu ships it as a snap)
    steps:
      - run: apt-get update -q && apt-get install -y -q git python3 python3-venv python3-dev gcc
      - uses: actions/checkout@v4
      - run: bash .ci/run

  report:
    runs-on: ubuntu-latest
    container: debian:12
    steps:
      - run: apt-get update -q && apt-get install -y -q git python3 python3-venv python3-dev gcc tox
      - uses: actions/checkout@v4
      - run: tox -e report
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: smoke-report
          path: .tox/smoke-report/
