"""The command line's own texts: --version, the main help and each command's options, whose
defaults come from the core's constants."""

from __future__ import annotations

import argparse
import pathlib
import re
import subprocess
import sys

import pytest

import it2fpid
from it2fpid import _core, cli

COMMANDS = ["reproduce", "sweep", "calibrate", "robustness", "explore", "figures", "demo"]


def help_text(capsys, *argv: str) -> str:
    with pytest.raises(SystemExit) as e:
        cli.main([*argv, "--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    # one paragraph per option: argparse wraps at the terminal's width
    return re.sub(r"\s+", " ", out)


def test_version_prints_the_package_version(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out.strip() == f"it2fpid {it2fpid.__version__}"


def test_the_installed_command_and_python_m_print_the_same_help():
    # the console script installed beside this interpreter, whatever PATH says
    script = str(pathlib.Path(sys.executable).with_name("it2fpid"))
    runs = [
        subprocess.run(cmd, capture_output=True, text=True, check=True)
        for cmd in ([sys.executable, "-m", "it2fpid", "--help"], [script, "--help"])
    ]
    assert runs[0].stdout.replace("__main__.py", "it2fpid") == runs[1].stdout
    assert "usage: it2fpid" in runs[1].stdout


def test_the_main_help_is_plain_words_and_lists_every_command(capsys):
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    out = capsys.readouterr().out
    for markup in ("``", ":func:", ":class:", "* "):
        assert markup not in out, markup
    assert "COMMAND" in out.splitlines()[0]
    listed = out.split("commands:\n")[1].split("\n\n")[0].splitlines()
    assert [line.split()[0] for line in listed] == COMMANDS
    assert "--version" in out and "examples:" in out


def test_a_missing_command_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main([])
    assert e.value.code == 2
    assert "COMMAND" in capsys.readouterr().err


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_a_description_and_explains_every_option(capsys, command):
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    p = sub.choices[command]
    assert p.description and "``" not in p.description
    for action in p._actions:
        assert action.help, (command, action.option_strings)
    text = help_text(capsys, command)
    assert text.startswith(f"usage: it2fpid {command}")


def test_reproduce_shows_the_units_and_each_presets_defaults_from_the_core(capsys):
    text = help_text(capsys, "reproduce")
    for unit in ("[1/m]", "[s/m]", "[m/s]", "[m/s^2]", "[m^2]", "[% of the step]"):
        assert unit in text, unit
    for name, preset in _core.PRESETS.items():
        for g in ("kp", "kd", "ka", "kb"):
            assert f"{name}: {preset[g]:.4g}" in text, (name, g)
        assert f"{name}: {preset['metric']}" in text
        assert f"{name}: {preset['reference']}" in text
    default = next(iter(_core.PRESETS))
    assert _core.DEFAULT_GAINS == {g: _core.PRESETS[default][g] for g in _core.DEFAULT_GAINS}
    assert f"(default: {default})" in text
    assert f"{default}: {_core.PRESETS[default]['speed']:.4g}" in text


def test_sweep_shows_each_presets_grid_from_the_core(capsys):
    text = help_text(capsys, "sweep")
    for name, grid in _core.SWEEP_GRIDS.items():
        for v in grid.values():
            assert f"{name}: {len(v)} values {min(v):.4g} to {max(v):.4g}" in text
    assert "--scheduler ADDRESS" in text and "--jobs N" in text


def test_explore_shows_the_study_defaults(capsys):
    from it2fpid import robustness

    text = help_text(capsys, "explore")
    scales = " ".join(f"{k:g}" for k in robustness.NOISE_SCALES if k > 0)
    assert f"(default: {scales})" in text
    assert ", ".join(_core.WIND_LEVELS) in text
    assert "paired Monte Carlo runs per condition, 2 to 100000 (default: 20)" in text


def test_calibrate_and_demo_show_their_defaults(capsys):
    text = help_text(capsys, "calibrate")
    d = _core.CALIBRATE_DEFAULTS
    options = {"budget": "budget", "seed": "seed", "chains": "chains"}
    options["samples"] = "robustness_samples"
    for option, key in options.items():
        assert re.search(rf"--{option} \S+ [^()]*\(default: {d[key]}\)", text), option
    assert "(default: 1001)" in help_text(capsys, "demo")


def test_the_parsed_defaults_are_the_ones_the_help_states():
    parser = cli.build_parser()
    rob = parser.parse_args(["explore"])
    assert rob.noise_scales == [0.25, 0.5, 1.0, 2.0, 4.0]
    assert (rob.runs, rob.budget, rob.seed) == (20, 300, 0)
    assert rob.wind_levels == list(_core.WIND_LEVELS)
    cal = parser.parse_args(["calibrate"])
    assert (cal.budget, cal.seed, cal.chains, cal.samples) == (2000, 0, 4, 100)
    rep = parser.parse_args(["reproduce"])
    assert rep.preset == next(iter(_core.PRESETS))
    assert all(getattr(rep, g) is None for g in ("kp", "kd", "ka", "kb", "speed", "metric"))
