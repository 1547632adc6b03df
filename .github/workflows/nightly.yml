# Nightly: the fuzz targets (job fuzz, below) and the regression of the protocol outputs: the whole tests_lab/nightly
# suite (demlab regress) against its stored baselines. The report (index.md,
# figures of the cases that moved, run files, logs) and the JUnit file are
# kept as an artifact whether the suite passed or not. The quick part of the
# suite runs on every commit through .ci/run (ctest: regress_nightly_quick).
name: nightly

on:
  schedule:
    - cron: "17 2 * * *"   # 02:17 UTC every night
  workflow_dispatch: {}

jobs:
  regress:
    runs-on: ubuntu-latest
    container: debian:12
    timeout-minutes: 60
    steps:
      - name: git (for the checkout and the build's git revision)
        run: apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends git ca-certificates
      - uses: actions/checkout@v4
      - name: build
        run: |
          git config --global --add safe.directory "$GITHUB_WORKSPACE"
          ./demlab.sh build
      - name: demlab regress tests_lab/nightly
        run: |
          # The commit time pins the run files' 'created' attribute: the same
          # commit gives byte-identical run files (docs/regression.md, Reproducibility).
          export SOURCE_DATE_EPOCH=$(git log -1 --format=%ct)
          build/demlab regress tests_lab/nightly --jobs "$(nproc)" --out nightly_report \
            --junit nightly_report/junit.xml
      - name: keep the report
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: nightly-regression-report
          path: nightly_report
          retention-days: 30

  # The parsers under libFuzzer (tests/fuzz; docs/testing.md "Fuzzing and sanitizers"):
  # each target for 5 minutes from the seeds, ASan + UBSan, failing on any
  # finding. Too long for every commit (.ci/run replays the past findings in
  # the unit tests instead); the inputs found are kept as an artifact.
  fuzz:
    runs-on: ubuntu-latest
    container: debian:12
    timeout-minutes: 60
    steps:
      - name: git
        run: apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends git ca-certificates
      - uses: actions/checkout@v4
      - name: ./demlab.sh fuzz 300
        run: |
          git config --global --add safe.directory "$GITHUB_WORKSPACE"
          ./demlab.sh fuzz 300
      - name: keep the findings
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: fuzz-findings
          path: |
            build-fuzz/tests/fuzz/findings_*
            build-fuzz/fuzz_tests.log
          retention-days: 30
          if-no-files-found: ignore
