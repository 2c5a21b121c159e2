"""Learned stereo perception for the classical followers: the same camera frames the DNN reads.

``config`` (the detector's sizes, no torch), ``labels`` (training targets
from logged poses through the project's camera geometry), ``net`` (the
torch network, for training and export only), ``detector`` (the run-time
detector on onnxruntime, no torch), ``follower`` (the ``*-vision-v1`` and
``*-vision-v2`` followers: a classical controller fed by the camera
detector).  Detector v2, which reports every person with an appearance
descriptor, has the same pieces with ``people_`` in front: ``people_config``,
``people_labels``, ``people_net``, ``people_detector``.
"""

#: The classical twin of each vision follower (same controller, the simulated detector).
TWINS: dict[str, str] = {"pursuit-kf-vision-v1": "pursuit-kf-v1", "mpc-vision-v1": "mpc-v1",
                         "l-psi-vision-v1": "l-psi-v1", "pursuit-kf-vision-v2": "pursuit-kf-v2",
                         "mpc-vision-v2": "mpc-v3", "l-psi-vision-v2": "l-psi-v2"}
