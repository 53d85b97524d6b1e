"""The CLI's help formatter (bifurc.cli.main.HelpFormatter): sized to the terminal only when it formats.

Truth: argparse's own HelpFormatter on the same parser and terminal width (``COLUMNS``) gives the
same help text; building the parser and parsing a command line asks nothing of the terminal.
"""
import argparse
import shutil

import pytest

from bifurc.cli import main as cli_main


def _continue_parser(formatter_class):
    parser = cli_main.build_parser("continue_")
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    p = sub.choices["continue"]
    p.formatter_class = formatter_class
    return parser, p


@pytest.mark.parametrize("columns", ["40", "60", "100", "200"])
def test_help_is_argparses_at_the_terminal_width(monkeypatch, columns):
    monkeypatch.setenv("COLUMNS", columns)
    _, ours = _continue_parser(cli_main.HelpFormatter)
    _, theirs = _continue_parser(argparse.HelpFormatter)
    assert ours.format_help() == theirs.format_help()
    assert ours.format_usage() == theirs.format_usage()
    top, _ = _continue_parser(cli_main.HelpFormatter)
    top_theirs = argparse.ArgumentParser(prog="bifurc", description=cli_main.__doc__.splitlines()[0])
    assert top.format_usage().split()[:2] == top_theirs.format_usage().split()[:2]


def test_parsing_asks_nothing_of_the_terminal(monkeypatch):
    calls = []
    real = shutil.get_terminal_size
    monkeypatch.setattr(shutil, "get_terminal_size", lambda *a, **k: calls.append(1) or real(*a, **k))
    argv = "continue capsule --cycle --set eta_in=5.5 --vary eta_in --range 5.5:6 --from-integration 500 --json".split()
    parser = cli_main.build_parser(cli_main._command_module(argv))
    args = parser.parse_args(argv)
    assert args.vary == "eta_in" and args.range == [(5.5, 6.0)]
    assert calls == []
    parser.format_help()
    assert calls  # asked once it formats
