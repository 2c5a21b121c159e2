"""The CLI through real pipes: whole tables when stdout is not a terminal, units kept in headers,
``--json`` everywhere a table prints, and a closed pipe that ends quietly."""

from __future__ import annotations

import io
import json
import subprocess
import sys

from ftl.render import Output

FTL = [sys.executable, "-m", "ftl"]


def piped(*args: str) -> subprocess.CompletedProcess:
    """``ftl ARGS | cat``: stdout is a pipe, not a terminal."""
    first = subprocess.Popen([*FTL, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    cat = subprocess.run(["cat"], stdin=first.stdout, capture_output=True, text=True, timeout=120)
    first.stdout.close()
    first.wait(timeout=120)
    assert first.returncode == 0, first.stderr.read()
    return cat


def test_a_piped_table_prints_every_cell_whole():
    text = piped("nets", "summary", "--size", "paper").stdout
    assert "| RN | paper | 96x160 | 2,216,618 | 1,774,250 | -19.96% | -19.84% |" in text
    listing = piped("list").stdout
    assert "| duration [s] |" in listing
    assert ("| pursuit-kf-v1 | Kalman-tracked pure pursuit along the pedestrian's path, LQR distance keeping |"
            in listing)


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_units_in_headers_survive_on_a_terminal():
    screen = Terminal()
    Output(stdout=screen).table("t", [["gap error RMS [m]", "compute p50 [ms]"], ["0.1", "[2]"]])
    text = screen.getvalue()
    assert "[m]" in text and "[ms]" in text and "[2]" in text


def test_every_table_command_takes_json():
    from ftl import build_parser

    parser = build_parser()
    for command in (["list"], ["run", "--follower", "x", "--scenario", "y"], ["record", "--protocol", "paper",
                    "--out", "o"], ["nets", "summary"], ["train", "mcn", "--data", "d", "--out", "o"],
                    ["evaluate", "--data", "d"], ["export", "--out", "o"], ["sweep", "s", "--out", "o"],
                    ["report", "d"], ["demo"]):
        assert parser.parse_args([*command, "--json"]).json is True, command
    rows = json.loads(subprocess.run([*FTL, "nets", "summary", "--size", "compact", "--json"], capture_output=True,
                                     text=True, check=True).stdout)
    assert {r["network"] for r in rows} == {"MCN", "RN"}


def test_a_closed_pipe_ends_quietly(tmp_path):
    proc = subprocess.Popen([*FTL, "run", "--follower", "pid-gap-v1", "--scenario", "vanish", "--json", "--out",
                             str(tmp_path)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader is gone before the command writes (`| head -c 0`)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0 and b"Traceback" not in err and b"BrokenPipe" not in err, err.decode()
    assert (tmp_path / "pid-gap-v1__vanish-v1__seed0.metrics.json").exists()
