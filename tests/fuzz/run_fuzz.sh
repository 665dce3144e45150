#!/usr/bin/env bash
# Runs one libFuzzer harness from its committed seed corpus (tests/fuzz/corpus/NAME) with its
# dictionary (tests/fuzz/NAME.dict, if any). New inputs go to a scratch corpus, never to the
# source tree; a crash is written to $NTRFC_FUZZ_ARTIFACTS (default: the current directory).
#   tests/fuzz/run_fuzz.sh BINARY NAME [libFuzzer flags...]   e.g. -runs=1000000, -max_total_time=10
# NTRFC_FUZZ_CORPUS=DIR keeps the grown corpus in DIR instead of a temporary directory.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
bin=$1 name=$2
shift 2
seeds=$here/corpus/$name
[[ -d $seeds ]] || { echo "run_fuzz: no seed corpus $seeds" >&2; exit 2; }
if [[ -n ${NTRFC_FUZZ_CORPUS:-} ]]; then
  work=$NTRFC_FUZZ_CORPUS
  mkdir -p "$work"
else
  work=$(mktemp -d "${TMPDIR:-/tmp}/ntrfc-fuzz-$name.XXXXXX")
  trap 'rm -rf "$work"' EXIT
fi
flags=(-seed=1 -max_len=4096 -timeout=10 -print_final_stats=1)
[[ -f $here/$name.dict ]] && flags+=(-dict="$here/$name.dict")
artifacts=${NTRFC_FUZZ_ARTIFACTS:-$PWD}
exec "$bin" "${flags[@]}" -artifact_prefix="$artifacts/$name-" "$@" "$work" "$seeds"
