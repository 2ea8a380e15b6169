#!/usr/bin/env bash
# bridgecheck: one entry point that does all set-up on a fresh Debian/Ubuntu machine, then runs a job.
#
#   bash run.sh report   # set up, then write the design-check report of examples/crh3_32m.toml
#   bash run.sh test     # set up, then lint (ruff), type-check (mypy) and run the whole test suite
#   bash run.sh shell    # set up, then open a shell with the environment active
#
# Idempotent: the second run reuses the virtual environment and the system packages of the first.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$here"
job="${1:-report}"
shift || true

bash scripts/bootstrap.sh
# shellcheck disable=SC1091
source .venv/bin/activate
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-1}" OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}" MKL_NUM_THREADS="${MKL_NUM_THREADS:-1}"
export MPLBACKEND=Agg

case "$job" in
  report)
    mkdir -p out
    rc=0
    bridgecheck check examples/crh3_32m.toml -o out/crh3_32m_report.pdf "$@" || rc=$?
    # exit status 1 means "a check fails": the report was written and says which one.
    if [ "$rc" -eq 1 ]; then
      echo "report written to out/crh3_32m_report.pdf; at least one check fails (see its check summary)"
      rc=0
    elif [ "$rc" -eq 0 ]; then
      echo "report written to out/crh3_32m_report.pdf"
    fi
    exit "$rc"
    ;;
  test)
    # lint and types first (configured in pyproject.toml), then the whole suite
    ruff check src tests benchmarks examples
    ruff format --check src tests benchmarks examples
    mypy
    python -m pytest tests "$@"
    ;;
  shell)
    exec bash -i
    ;;
  *)
    echo "usage: bash run.sh [report|test|shell] [extra arguments]" >&2
    exit 2
    ;;
esac
