"""One module per command: each module of ``COMMAND_MODULES`` registers exactly one command."""

from __future__ import annotations

import argparse
import importlib

from bridgecheck.cli.app import COMMAND_MODULES, build_parser


def _commands(parser: argparse.ArgumentParser) -> list[str]:
    actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return [name for a in actions for name in a.choices]


def test_each_command_module_registers_one_command_named_after_it() -> None:
    for module_name in COMMAND_MODULES:
        parser = argparse.ArgumentParser()
        importlib.import_module(module_name).register(parser.add_subparsers())
        assert _commands(parser) == [module_name.rsplit(".", 1)[1]]


def test_the_parser_lists_the_command_modules_in_order() -> None:
    assert _commands(build_parser()) == [m.rsplit(".", 1)[1] for m in COMMAND_MODULES]
    assert _commands(build_parser()) == [
        "trains",
        "resonance",
        "modes",
        "sweep",
        "check",
        "rules",
        "study",
        "batch",
        "irregularity",
    ]
