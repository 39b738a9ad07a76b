"""Every command of the documentation's tutorial (docs/tutorial.md) runs as written.

The tutorial is read as a user reads it: its first YAML block is the hand file, and each ``$ cagekit``
line (with its ``\\`` continuations) is one command, run in-process in a scratch folder in the order
given. The first one, on the still empty hand file, must fail with the documented one-line error; the
others must succeed and write the files they name. Output values are not compared (they move with
the code); the page's console blocks show one run.
"""

from __future__ import annotations

import importlib.util
import re
import shlex
from pathlib import Path

import pytest

from tests.cli.helpers import run_cli

TUTORIAL = Path(__file__).resolve().parents[1] / "docs" / "tutorial.md"


def _hand_yaml(text: str) -> str:
    return re.search(r"```yaml\n(.*?)```", text, re.S).group(1)


def _commands(text: str) -> list[tuple[list[str], list[str]]]:
    """(argv after 'cagekit', the console lines that follow it) for every '$ cagekit' line."""
    out = []
    for block in re.findall(r"```console\n(.*?)```", text, re.S):
        lines = block.splitlines()
        i = 0
        while i < len(lines):
            line = lines[i]
            if line.startswith("$ cagekit "):
                cmd = line[2:]
                while cmd.endswith("\\"):
                    i += 1
                    cmd = cmd[:-1] + " " + lines[i].strip()
                j = i + 1
                shown = []
                while j < len(lines) and not lines[j].startswith("$ "):
                    shown.append(lines[j])
                    j += 1
                out.append((shlex.split(cmd)[1:], shown))
            i += 1
    return out


def test_tutorial_commands_run_as_written(tmp_path, monkeypatch, capsys):
    text = TUTORIAL.read_text()
    commands = _commands(text)
    assert len(commands) >= 9
    monkeypatch.chdir(tmp_path)
    hand = Path("my_hand.yaml")
    hand.write_text("")  # `touch my_hand.yaml`
    argv, shown = commands[0]
    rc, _, err = run_cli(capsys, *argv)
    assert rc == 2 and err.strip() == shown[0], err
    hand.write_text(_hand_yaml(text))
    has_mujoco = importlib.util.find_spec("mujoco") is not None
    for argv, _ in commands[1:]:
        if argv[0] in ("export", "validate") and not has_mujoco:
            continue
        rc, out, err = run_cli(capsys, *argv)
        assert rc == 0, f"cagekit {' '.join(argv)}: exit {rc}\n{err}"
        if "--out" in argv:
            assert Path(argv[argv.index("--out") + 1]).is_file(), argv
    if not has_mujoco:
        pytest.skip("MuJoCo (the sim extra) is not installed: the tutorial's export and validate were not run")
