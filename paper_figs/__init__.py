"""Every table and figure of *Follow the Leader*, rebuilt from this project, beside the paper's own numbers.

``python -m paper_figs [--out DIR] [--quick] [--only NAME]`` (also ``ftl paper``)
builds the items of :data:`paper_figs.items.ITEMS`, one module each, in the
paper's order, into ``docs/paper/`` by default, and writes its README with
our figure or table, the paper's values beside it, and where and why they
differ.  Every number comes from the project's code, networks, drive logs
and episodes; the only literal numbers are the paper's, labelled as such.
"""
