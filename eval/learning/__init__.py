"""Learning: drive logs, the recording protocols (what) and the recorder (how), training, DAgger, evaluation.

Logs and recording need h5py only; samples, training and offline evaluation import torch.
"""

#: The splits and data sets of the recording protocols ("all" selects every one).
SPLITS = ("all", "train", "test")
DATASETS = ("all", "classifier", "regression", "detector", "people")
#: A log of the extended protocol that serves both networks (a walking pedestrian, commands and visibility).
BOTH = "both"
#: The recording protocols: the paper's, the extended one for the learned follower that drives, the
#: stereo detector's random poses, and expert-v3 on the walks of the tune-v2 suite (other people, clutter,
#: every sensing condition), and detector v2's random views of several people among person-like poles.
PROTOCOLS = ("paper", "extended", "detector", "tune-v2", "people")
