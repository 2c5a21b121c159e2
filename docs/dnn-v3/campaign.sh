#!/usr/bin/env bash
# dnn-hierarchy-v3's compute (issue 26), every stage resumable: re-run it and it runs only what is missing.
#
#   bash docs/dnn-v3/campaign.sh [STAGE]   # STAGE: record, mcn, rn-gated, rn-base, evaluate, dagger-gated,
#                                          # dagger-base or all (default); ROUNDS=K (default 0) DAgger rounds
#
# 1. record: expert-v3's demonstrations on tune-v2/train (+ the paper's classifier logs), data/tune-v2 (3.2 GB,
#    not committed: the recording is deterministic, log for log, so a fresh machine re-records it in 5 minutes);
# 2. mcn, rn-gated, rn-base: round 0 of both arms of the ablation, one torch thread each so that two run side by
#    side on two cores; the RN behind the leader gate (the stated departure) and without it (the paper's input)
#    differ in --leader-gate only.  Each writes train.csv, checkpoint.pt and its network file under
#    docs/dnn-v3/train/, committed as it goes: a session that stops mid-way leaves the last finished epoch,
#    and the next one resumes it (--resume refuses other settings);
# 3. evaluate: offline figures of both arms on the recording's held-out split;
# 4. dagger-gated, dagger-base: ftl dagger from stage 2's networks, rolling out tune-v2/train and validating
#    every round closed loop on tune-v2/val's 420 episodes (the same for both arms); ROUNDS=0 evaluates the
#    starting networks only, and a later ROUNDS=K goes on from the last finished round.  A round's rollout
#    logs are not committed (docs/dnn-v3/.gitignore; GB of frames): on a fresh machine a round whose training
#    was cut off rolls out again, deterministically, then resumes that training from its committed checkpoint.
#    python -m tools.compare_rounds pairs the two arms round by round (the ablation).
# Nothing here reads a test suite.
set -euo pipefail
STAGE=${1:-all}
DATA=data/tune-v2
TRAIN=docs/dnn-v3/train
RN_RECIPE=(--epochs 14 --batch-size 16 --learning-rate 0.01 --momentum 0.9 --seed 0 --threads 1
    --throttle-label signed-brake)
ROUNDS=${ROUNDS:-0}
MCN_RECIPE=(--epochs 6 --batch-size 8 --learning-rate 0.01 --momentum 0.9 --seed 0 --threads 1)

train() {  # train NETWORK OUT ARGS...: a new run, or the resumption of the one in OUT
    local network=$1 out=$2
    shift 2
    local resume=()
    [ -f "$out/checkpoint.pt" ] && resume=(--resume)
    ftl train "$network" --data "$DATA" --out "$out" "$@" "${resume[@]}"
}

want() { [ "$STAGE" = all ] || [ "$STAGE" = "$1" ]; }

if want record; then ftl record --protocol tune-v2 --scale 1 --workers 1 --out "$DATA"; fi
if want mcn; then train mcn "$TRAIN/mcn" "${MCN_RECIPE[@]}"; fi
if want rn-gated; then train rn "$TRAIN/rn-gated" "${RN_RECIPE[@]}" --leader-gate; fi
if want rn-base; then train rn "$TRAIN/rn-base" "${RN_RECIPE[@]}"; fi
if want evaluate; then
    for arm in gated base; do
        ftl evaluate --data "$DATA" --mcn "$TRAIN/mcn/mcn.pt" --rn "$TRAIN/rn-$arm/rn.pt" \
            --out "docs/dnn-v3/evaluation/round-0-$arm"
    done
fi
dagger() {  # dagger ARM ARGS...: a new run, or the resumption of the one in docs/dnn-v3/dagger-ARM
    local out=docs/dnn-v3/dagger-$1
    shift
    local resume=()
    [ -f "$out/settings.json" ] && resume=(--resume)
    ftl dagger --data "$DATA" --mcn "$TRAIN/mcn/mcn.pt" --expert expert-v3 --rollout-protocol tune-v2 \
        --validation-suite tune-v2/val --threads 1 --rounds "$ROUNDS" --out "$out" "$@" "${resume[@]}"
}
if want dagger-gated; then
    dagger gated --rn "$TRAIN/rn-gated/rn.pt" --learner followers.dnn.gated:DnnGatedFollower --leader-gate
fi
if want dagger-base; then dagger base --rn "$TRAIN/rn-base/rn.pt" --learner dnn-hierarchy-v2; fi
