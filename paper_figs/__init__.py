"""Scripts that rebuild the paper's figures in the paper's own layout (none yet).

Today the paper's parameter/FLOP table comes from ``ftl nets summary``, its
confusion matrix and RMSE figures from ``ftl evaluate``, and the comparison
with the baselines from ``ftl sweep`` + ``ftl report``.
"""
