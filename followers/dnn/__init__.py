"""The paper's hierarchical DNN follower: MCN gate, RN driver (PyTorch; ONNX Runtime for inference).

Importing this package imports no torch: :mod:`config` and :mod:`supervisor`
are plain Python; :mod:`nets`, :mod:`summary` and the torch backend load
torch when used.
"""
