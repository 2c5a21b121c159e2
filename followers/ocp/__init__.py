"""The MPC at embedded-solver speed: the optimal-control problem laid out stage by stage.

``mpc-v1`` (:mod:`followers.mpc`) hands casadi one flat NLP.  Here the same
problem is written the way structure-exploiting solvers need it, and solved
the way embedded MPC does:

- :mod:`followers.ocp.staged` -- the problem stage by stage (variables
  ``x0 u0 x1 u1 ... xN``, constraints ``gap0 path0 gap1 path1 ...``), for the
  kinematic bicycle (``mpc-v2``) or the single-track model (``mpc-st-v1``);
- :mod:`followers.ocp.rti` -- Gauss-Newton SQP steps with HPIPM, one per
  control step from the shifted previous solution (real-time iteration, as
  acados' SQP-RTI) or iterated to convergence;
- :mod:`followers.ocp.nlp` -- the same problem through casadi's ``fatrop``
  and ``sqpmethod`` + ``hpipm`` (full solves; the benchmark compares them);
- :mod:`followers.casadi_jit` -- the generated derivative code compiled once per
  machine, with a clean fallback when there is no C compiler;
- :mod:`followers.ocp.follower` -- the followers.

Nothing here is imported by ``import followers``; casadi loads when one of
these followers is built.
"""
