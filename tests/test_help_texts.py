"""The help texts of both programs describe the commands, never the work's
history: no "issue N", no "the numerics issue"."""

from __future__ import annotations

import argparse
import re

import pytest

from formac.cli import _parser as formac_parser
from rotor_example.accuracy import _parser as accuracy_parser
from rotor_example.cli import build_parser as rotor_parser


def _helps(parser: argparse.ArgumentParser):
    yield parser.format_help()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                yield from _helps(sub)


@pytest.mark.parametrize("parser", [formac_parser, rotor_parser, accuracy_parser])
def test_no_help_text_refers_to_issues(parser):
    texts = list(_helps(parser()))
    assert texts  # the program and each of its commands
    for text in texts:
        assert not re.search(r"\bissues?\b", text, re.IGNORECASE), text
