# The held-out walks (examples/heldout/): never trained on and never used to select a model or
# a setting; every follower on four walk shapes, three seeds (issue 11's held-out target).
#   ftl sweep examples/heldout.yaml --out runs/heldout --workers 2 && ftl report runs/heldout
name: heldout
description: every registered follower on four walk shapes no network was trained or selected on
followers: all
scenarios: [heldout/heldout-figure-eight.yaml, heldout/heldout-hairpin.yaml, heldout/heldout-slalom.yaml,
            heldout/heldout-spiral.yaml]
seeds: [0, 1, 2]
