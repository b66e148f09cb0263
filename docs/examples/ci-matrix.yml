# A study split over a CI matrix (GitHub Actions): one job per shard, each uploading its
# folder; one job merges them and gates the result against the committed baseline.
# Copy to .github/workflows/ in a repository that builds shading-study.
# Not run on GitHub: its commands (run --shard I/4, merge, check) are the ones the tests run.
name: shading-study
on: [push]
jobs:
  shard:
    runs-on: ubuntu-24.04
    strategy:
      matrix:
        shard: [1, 2, 3, 4]
    steps:
      - uses: actions/checkout@v4
      - run: sudo apt-get update && sudo apt-get install -y mesa-vulkan-drivers
      - run: cargo run --release -- run --suite default --shard ${{ matrix.shard }}/4 --quiet --out shard
      - uses: actions/upload-artifact@v4
        with: { name: "shard-${{ matrix.shard }}", path: shard }
  merge:
    needs: shard
    runs-on: ubuntu-24.04
    steps:
      - uses: actions/checkout@v4
      - uses: actions/download-artifact@v4
        with: { pattern: "shard-*", path: shards }
      # Every runner is another machine: the answers rank by evaluations (say --measure,
      # on a runner with the drivers, to measure the finalists together instead).
      - run: cargo run --release -- merge shards/shard-* --out reports/latest
      - run: cargo run --release -- check --current reports/latest/summary.json
      - uses: actions/upload-artifact@v4
        with: { name: report, path: reports/latest }
