"""Scripts that rebuild the paper's tables and figures from eval/ outputs.

Nothing here yet: the paper's figures need the DNN follower and the sweep
report, which later issues build.
"""
