"""Everything that runs followers and judges them, one subpackage per job.

``episode`` (one closed-loop episode: scenarios, walks, runner, trajectory,
metrics, its plot), ``sweep`` (grids of episodes: spec, execution, report),
``data`` (drive logs, recording, training and offline evaluation of the DNN),
``cli`` (the ``ftl`` command: parse and render only) and ``gym_env``.
Importing this package imports none of them.
"""
