"""Run inside a venv that holds only the installed wheel (no extras): every module imports or names its extra.

``python tests/wheel_checks.py`` is run by ``tests/test_wheel.py`` from outside the checkout; it prints
one line per module that raised something other than the missing-extra error, and exits 1 if any did.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys

PACKAGES = ("vehicle_model", "followers", "eval", "onboard", "paper_figs", "ftl")


def main() -> int:
    from vehicle_model.errors import MissingExtraError

    bad, missing, ok = [], 0, 0
    for package in PACKAGES:
        root = importlib.import_module(package)
        if "site-packages" not in (root.__file__ or ""):
            print(f"{package} was imported from {root.__file__}, not from the installed wheel")
            return 1
        names = [package] + [m.name for m in pkgutil.walk_packages(root.__path__, package + ".")]
        for name in names:
            if name.endswith("__main__"):
                continue
            try:
                importlib.import_module(name)
                ok += 1
            except MissingExtraError as err:
                missing += 1
                if "extra: pip install 'follow-the-leader[" not in str(err):
                    bad.append(f"{name}: {err}")
            except Exception as err:  # noqa: BLE001 - every other failure is reported
                bad.append(f"{name}: {type(err).__name__}: {err}")
    from followers.param_sets import parameter_set, parameter_sets

    if "tuned-tune-v1" not in parameter_sets("klancar-v1"):  # package data: the shipped parameter sets
        bad.append("followers/tuned/: the shipped parameter sets are not in the wheel")
    else:
        parameter_set("klancar-v1", "tuned-tune-v1")
    for line in bad:
        print(line)
    print(f"{ok} modules imported, {missing} named their missing extra, {len(bad)} failed otherwise")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
