# csynth batch in GitHub Actions: on every push and pull request, synthesize every spec under
# $SPECS (searched recursively for *.yaml / *.yml), publish one JUnit test case per spec (a
# failed spec is a failed test with csynth's one-line message), and keep the mechanism files,
# SVG diagrams and reports as a build artifact.
#
# Use: copy this file to .github/workflows/csynth-batch.yml in the repository that holds your
# specs, and set CSYNTH (what pip should install) and SPECS (the folder of specs) below.
# Exit codes of the batch step: 0 every spec realized, 1 some spec failed (the job fails, the
# report and artifact are still published), 2 usage error (no specs, colliding or unwritable outputs).
name: csynth batch

on:
  push:
  pull_request:
  workflow_dispatch:

permissions:
  contents: read
  checks: write   # the JUnit report becomes a check run (pull requests from forks get annotations only)

jobs:
  synthesize:
    runs-on: ubuntu-latest
    timeout-minutes: 30
    env:
      # "." when this repository is csynth itself; otherwise csynth's git URL pinned to a tag or
      # commit, e.g. "csynth @ git+https://github.com/<owner>/csynth@<tag>"
      CSYNTH: "."
      # the folder of specs to synthesize ("examples/" when this repository is csynth itself)
      SPECS: "specs/"
    steps:
      - uses: actions/checkout@v4

      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"

      - name: Install csynth
        run: python -m pip install "$CSYNTH"

      - name: Synthesize the specs
        # --jobs defaults to the runner's CPUs; outputs do not depend on it (seeds come from the specs)
        run: csynth batch "$SPECS" --out out --junit out/junit.xml --report out/report.json

      - name: Publish the JUnit report
        if: always()
        uses: mikepenz/action-junit-report@v5
        with:
          report_paths: out/junit.xml
          check_name: csynth batch
          annotate_only: ${{ github.event_name == 'pull_request' && github.event.pull_request.head.repo.fork }}

      - name: Upload mechanisms, diagrams and reports
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: csynth-out
          path: out/
          if-no-files-found: warn
