#!/bin/sh
# lib:bench's results store and docs/benchmark.md, in one command (from the repository root):
#   sh benchmarks/bench_all.sh
# The three steps docs/benchmark.md lists; each resumes what is already in the store.
set -e
DB=benchmarks/results/bench.db
.venv/bin/python benchmarks/build_library.py --sets bench --exact-time-limit 60 \
    --hard-time-limit 120 --hard-max-fires 50 --hard-max-gap 0.05 --jobs 2 --db "$DB"
.venv/bin/creds benchmark instances/library/bench/bench-5x10-*.json \
    instances/library/bench/bench-5x15-*.json instances/library/bench/bench-3x15-*.json \
    --methods cpsat,milp --time-limit 20 --jobs 1 --db "$DB" --resume
.venv/bin/python benchmarks/bench_doc.py --db "$DB" --ship benchmarks/results/bench.db.gz
