# Measured figures cannot drift: every number with a unit or a % that a page below quotes is
# either generated into it from its source (a `<!-- generated from ... -->` block, see
# tools/sync_docs.py), or checked (listed under `checked` with the file that must hold it
# verbatim), or a design constant (listed under `constants`, with what it is).
# tests/test_docs_figures.py enforces it.
pages: [README.md]
constants:
  "95%": the confidence level of every interval the reports print
  "2 s": mpc-v1's prediction horizon (MpcSettings), a design choice
checked: {}
