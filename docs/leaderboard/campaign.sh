#!/usr/bin/env bash
# The test-v1 leaderboard's compute, every stage resumable: re-run it and it runs only what is missing.
#
#   bash docs/leaderboard/campaign.sh [DOCS]     # DOCS: the leaderboard folder (default docs/leaderboard)
#
# 1. every registered follower with its defaults, and the shipped tuned-tune-v1 sets, on test-v1 and
#    tune-v1/val (DOCS/runs/, a benchmark folder: python -m tools.pack_results keeps it one file per suite);
# 2. ftl tune (the same budget for every follower) for each follower without a shipped set, in runs/tune/,
#    its result copied to DOCS/tuned/<id>/;
# 3. after each tuning, those settings on test-v1 and tune-v1/val too, and the leaderboard written to DOCS.
# The privileged experts are not tuned.  Run it from the checkout whose code is to be measured; each
# follower's rows must all come from one source (ftl report refuses mixed ones).
set -euo pipefail
DOCS=${1:-docs/leaderboard}
TUNE=${TUNE:-runs/tune}
CHEAP_FIRST="expert-v1 expert-v2 pid-gap-v1 l-psi-v1 pursuit-kf-v1 klancar-v1 pid-gap-v2 l-psi-v2 pursuit-kf-v2
  klancar-v2 l-psi-vision-v1 pursuit-kf-vision-v1 dnn-hierarchy-v2 dnn-hierarchy-v1 mpc-v3 mpc-v2 mpc-st-v1 mpc-v1
  mpc-vision-v1"
bench() {
    # shellcheck disable=SC2086 - the follower list splits on purpose
    ftl benchmark $CHEAP_FIRST --param-set tuned-tune-v1 "$@" --suite test-v1 --suite tune-v1/val \
        --out "$DOCS/runs" --workers 2 --leaderboard-dir "$DOCS"
}
bench
tuned=()
for f in $CHEAP_FIRST; do
    case $f in expert-*) continue ;; esac
    [ -f "followers/tuned/$f/tuned-tune-v1.yaml" ] && continue
    if [ ! -f "$DOCS/tuned/$f/tuned.yaml" ]; then
        ftl tune "$f" --suite tune-v1 --out "$TUNE/$f" --workers 2
        mkdir -p "$DOCS/tuned/$f"
        cp "$TUNE/$f"/{tuned.yaml,history.csv,history.png,importances.csv,tune.json} "$DOCS/tuned/$f/"
    fi
    tuned+=(--tuned "$DOCS/tuned/$f/tuned.yaml")
    bench "${tuned[@]}"  # each follower's tuned rows as soon as it is tuned
done
