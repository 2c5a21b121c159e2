#!/usr/bin/env bash
# A leaderboard's compute, every stage resumable: re-run it and it runs only what is missing.
#
#   bash docs/leaderboard/campaign.sh VERSION [DOCS]   # VERSION: 1 or 2; DOCS default docs/leaderboard
#
# 1. every registered follower with its defaults, and the shipped tuned-tune-vVERSION sets, on test-vVERSION
#    and tune-vVERSION/val (DOCS/runs/, one benchmark folder for both versions: python -m tools.pack_results
#    keeps it one file per suite, committed);
# 2. ftl tune on tune-vVERSION (the same budget for every follower) for each follower without a shipped set,
#    in runs/tune-vVERSION/, its result copied to DOCS/test-vVERSION/tuned/<id>/;
# 3. after each tuning, those settings on the same suites too, and the leaderboard written to
#    DOCS/test-vVERSION/.
# The privileged experts are not tuned.  Run it from the checkout whose code is to be measured; each
# follower's rows on a suite must all come from one source (the leaderboard refuses mixed ones).
set -euo pipefail
V=${1:?usage: campaign.sh VERSION [DOCS]}
DOCS=${2:-docs/leaderboard}
BOARD="$DOCS/test-v$V"
CHEAP_FIRST="expert-v1 expert-v2 expert-v3 pid-gap-v1 l-psi-v1 pursuit-kf-v1 klancar-v1 pid-gap-v2 l-psi-v2 pursuit-kf-v2
  klancar-v2 l-psi-vision-v1 pursuit-kf-vision-v1 dnn-hierarchy-v2 dnn-hierarchy-v1 mpc-v3 mpc-v2 mpc-st-v1 mpc-v1
  mpc-vision-v1"
# followers registered after test-v1's leaderboard was complete are on test-v2 only
[ "$V" = 1 ] || CHEAP_FIRST="$CHEAP_FIRST pursuit-kf-vision-v2 l-psi-vision-v2 mpc-vision-v2"
bench() {
    # shellcheck disable=SC2086 - the follower list splits on purpose
    ftl benchmark $CHEAP_FIRST --param-set "tuned-tune-v$V" "$@" --suite "test-v$V" --suite "tune-v$V/val" \
        --out "$DOCS/runs" --workers 2 --leaderboard-dir "$BOARD"
}
bench
tuned=()
for f in $CHEAP_FIRST; do
    case $f in expert-*) continue ;; esac
    [ -f "followers/tuned/$f/tuned-tune-v$V.yaml" ] && continue
    if [ ! -f "$BOARD/tuned/$f/tuned.yaml" ]; then
        ftl tune "$f" --suite "tune-v$V" --out "runs/tune-v$V/$f" --workers 2
        mkdir -p "$BOARD/tuned/$f"
        cp "runs/tune-v$V/$f"/{tuned.yaml,history.csv,history.png,importances.csv,tune.json} "$BOARD/tuned/$f/"
    fi
    tuned+=(--tuned "$BOARD/tuned/$f/tuned.yaml")
    bench "${tuned[@]}"  # each follower's tuned rows as soon as it is tuned
done
