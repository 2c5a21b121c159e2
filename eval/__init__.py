"""Scenarios, the closed-loop runner, metrics, plots and the ``ftl`` CLI."""
