"""Which optional extra brings which library, and the one error a missing one gives.

The base install runs and compares every registered follower (the DNN ones
through onnxruntime); the extras add roles: ``data`` (h5py: drive logs,
``ftl record``, the replay camera), ``train`` (torch and onnx: training,
export, the torch backend; includes ``data``), ``dask`` (sweeps on a Dask
cluster), ``tune`` (Optuna: ``ftl tune``) and ``onboard`` (the car's runtime:
serial link, zenoh, MCAP, Foxglove, the ZED over OpenCV, the run's streaming
statistics).  Code that imports such a library does so
inside :func:`optional_imports`, so a missing one raises
:class:`~vehicle_model.errors.MissingExtraError` naming the extra.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

from vehicle_model.errors import MissingExtraError

DISTRIBUTION = "follow-the-leader"
#: Top-level module -> (the library's distribution, the extra that installs it).
EXTRA_OF = {
    "h5py": ("h5py", "data"),
    "torch": ("torch", "train"),
    "onnx": ("onnx", "train"),
    "dask": ("dask[distributed]", "dask"),
    "distributed": ("dask[distributed]", "dask"),
    "serial": ("pyserial", "onboard"),
    "zenoh": ("eclipse-zenoh", "onboard"),
    "mcap": ("mcap", "onboard"),
    "foxglove": ("foxglove-sdk", "onboard"),
    "cv2": ("opencv-python-headless", "onboard"),
    "ddsketch": ("ddsketch", "onboard"),
    "optuna": ("optuna", "tune"),
}


def missing_extra_message(module: str, needed_by: str = "this") -> str:
    """The one line that says which extra brings top-level module ``module``."""
    library, extra = EXTRA_OF[module]
    return (f"{needed_by} needs {library}, from the '{extra}' extra: "
            f"pip install '{DISTRIBUTION}[{extra}]'")


@contextmanager
def optional_imports(needed_by: str = "this") -> Iterator[None]:
    """Import an extra's libraries inside this block; a missing one raises :class:`MissingExtraError`.

    Parameters
    ----------
    needed_by
        What needs them (a module's ``__name__``, a command), named in the message.
    """
    try:
        yield
    except ModuleNotFoundError as err:
        top = (err.name or "").split(".")[0]
        if top not in EXTRA_OF:
            raise
        raise MissingExtraError(missing_extra_message(top, needed_by)) from None
