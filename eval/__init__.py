"""Everything that runs followers and judges them, one subpackage per job.

``episode`` (one closed-loop episode: scenarios, walks, runner, trajectory,
metrics, its plot), ``sweep`` (grids of episodes: spec, execution, report),
``learning`` (drive logs, the recording protocols and the recorder, training,
DAgger and offline evaluation of the learned networks) and ``gym_env``.
The ``ftl`` command sits above it (package ``ftl``), the car's runtime beside
it (``onboard``).  Importing this package imports none of them.
"""
