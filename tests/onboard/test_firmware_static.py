"""The firmware's static checks: cppcheck with the MISRA C:2012 addon on the protocol core and its general checks
on every C file (``make -C firmware check``), and the warnings every build of the core is held to."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from onboard.firmware_core import FIRMWARE_DIR, WARNINGS


@pytest.mark.skipif(shutil.which("cppcheck") is None or shutil.which("make") is None,
                    reason="cppcheck not installed (apt-get install cppcheck); .ci/run installs it")
def test_cppcheck_and_its_misra_addon_find_nothing_outside_the_listed_deviations():
    done = subprocess.run(["make", "-s", "-C", str(FIRMWARE_DIR), "check"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_every_deviation_is_given_with_its_reason():
    lines = (FIRMWARE_DIR / "misra-suppressions.txt").read_text().splitlines()
    rules = [line for line in lines if line and not line.startswith("//")]
    assert rules, "the list names its deviations"
    for rule in rules:
        number = rule.split(":")[0].removeprefix("misra-c2012-")
        assert any(line.startswith(f"// {number} (") for line in lines), f"{rule}: no reason given"


def test_the_host_build_of_the_core_treats_every_warning_as_an_error():
    assert {"-Wall", "-Wextra", "-Werror"} <= set(WARNINGS)
    makefile = (FIRMWARE_DIR / "Makefile").read_text()
    builds = [line for line in makefile.splitlines()
              if "ftl_protocol.c" in line and ("$(CC)" in line or "avr-gcc" in line)]
    assert len(builds) == 3 and all("-Wall -Wextra -Werror" in line for line in builds)
