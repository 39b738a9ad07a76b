"""Help texts cite the documentation's pages, not the project specification's sections (users do not have it)."""

from __future__ import annotations

import argparse
import re

from cagekit.cli.main import build_parser

SPEC_CITATION = re.compile(r"SPEC(\.md|'s| sections?\b| table\b| is silent)")


def _all_parsers(parser, path=("cagekit",)):
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _all_parsers(sub, path + (name,))


def test_no_help_text_cites_the_specification():
    seen = 0
    for path, parser in _all_parsers(build_parser()):
        seen += 1
        text = parser.format_help()
        assert not SPEC_CITATION.search(text), f"{' '.join(path)} --help: {SPEC_CITATION.search(text).group(0)!r}"
    assert seen > 20  # every command and sub-command was visited


def test_the_object_metavar_is_not_a_citation():
    assert not SPEC_CITATION.search("--object SPEC  the object, as a spec string")
    assert SPEC_CITATION.search("scores (SPEC section 4)")
