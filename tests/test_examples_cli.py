"""`hydrobearing examples`, `examples copy` and the top-level help: what a first-time user types first."""

from __future__ import annotations

import pytest

from hydrobearing.case import load_case
from hydrobearing.commands.cli import main
from hydrobearing.commands.examples import list_examples


def test_examples_lists_every_shipped_case_with_its_title(capsys):
    assert main(["examples"]) == 0
    printed = capsys.readouterr().out
    found = list_examples()
    assert len(found) >= 13
    for example in found:
        assert example.title, example.name
        assert any(line.startswith(example.name) and example.title in line for line in printed.splitlines())


def test_examples_copy_writes_a_case_that_loads(tmp_path, capsys):
    assert main(["examples", "copy", "elliptical-m0.4", str(tmp_path)]) == 0
    target = tmp_path / "elliptical-m0.4.toml"
    assert str(target) in capsys.readouterr().out
    assert load_case(target).bearing.clearance == pytest.approx(9e-5)


def test_examples_copy_refuses_an_unknown_name_listing_the_valid_ones(tmp_path, capsys):
    assert main(["examples", "copy", "elliptic", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "example must be one of" in err and "elliptical-m0.4" in err


def test_examples_copy_does_not_overwrite(tmp_path, capsys):
    assert main(["examples", "copy", "short-bearing", str(tmp_path)]) == 0
    assert main(["examples", "copy", "short-bearing.toml", str(tmp_path)]) == 2
    assert "exists already" in capsys.readouterr().err


def test_top_level_help_says_what_the_tool_is_for_and_lists_every_command(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["--help"])
    assert exit_.value.code == 0
    text = capsys.readouterr().out
    assert "hydrodynamic journal bearings" in text and "stiffness and damping" in text
    for command in ("examples", "solve", "sweep", "chart", "generate", "datasets", "train", "predict", "uq", "demo"):
        assert f"\n    {command} " in text, command
    assert "Parses arguments" not in text  # not the developer docstring
