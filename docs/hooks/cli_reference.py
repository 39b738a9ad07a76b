"""MkDocs hook: generated pages (the command-line reference, the example notebook) and a check of the hand-file page.

The command-line reference (``cli.md``) is generated from the argparse parsers.

Every command and sub-command of ``cagekit`` (as :func:`cagekit.cli.main.build_parser` builds them)
gets a heading and its ``--help`` text, so the page cannot drift from the code.  The help is
rendered at a fixed width of 80 columns, independent of the terminal that runs ``mkdocs``.

The example notebook page (``notebook.md``) is rendered from the stored notebook, its outputs and
figures included (no nbconvert needed).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

PAGE = "cli.md"

INTRO = """# Command-line reference

Generated from the command's own parsers when the documentation is built (the text of
`cagekit COMMAND --help`). User errors print one line on stderr and exit with code 2; `--json`
prints machine-readable results on stdout, and progress bars go to stderr.

The first command that computes anything compiles cagekit's Numba kernels (a minute or two, once;
see [Getting started](index.md#first-run)).
"""


def _subparsers(parser: argparse.ArgumentParser):
    for action in parser._actions:  # argparse has no public accessor for the sub-parsers
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help for a in action._choices_actions}
            for name, sub in action.choices.items():
                yield name, sub, helps.get(name)


def _walk(parser, path, depth, out):
    if depth > 0:
        anchor = "-".join(path[1:])
        out.append(f"{'#' * min(depth + 1, 4)} `{' '.join(path)}` {{#{anchor}}}\n")
    out.append("```text\n" + parser.format_help().rstrip() + "\n```\n")
    for name, sub, _ in _subparsers(parser):
        _walk(sub, path + [name], depth + 1, out)


def render() -> str:
    from cagekit.cli.main import build_parser

    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "82"  # argparse wraps at COLUMNS - 2: 80 columns fit the page
    try:
        parser = build_parser()
        out = [INTRO, "## Commands\n", "| command | what it does |\n| --- | --- |"]
        for name, _, help_ in _subparsers(parser):
            out.append(f"| [`cagekit {name}`](#{name}) | {(help_ or '').replace('|', '/')} |")
        out.append("\n## `cagekit` {#cagekit}\n")
        _walk(parser, ["cagekit"], 0, out)
        return "\n".join(out) + "\n"
    finally:
        if old is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old


NOTEBOOK = "examples/design_your_own_hand.ipynb"
NOTEBOOK_PAGE = "notebook.md"


def render_notebook(path) -> str:
    """The example notebook as a page: its markdown cells, its code, and its stored outputs (figures inline)."""
    import json

    nb = json.loads(Path(path).read_text())
    out = []
    for cell in nb["cells"]:
        src = "".join(cell["source"])
        if cell["cell_type"] == "markdown":
            out.append(src + "\n")
            continue
        if cell["cell_type"] != "code":
            continue
        out.append("```python\n" + src.rstrip() + "\n```\n")
        for o in cell.get("outputs", []):
            data = o.get("data", {})
            if o["output_type"] == "stream" and o.get("name") == "stdout":
                out.append("```text\n" + "".join(o["text"]).rstrip() + "\n```\n")
            elif "image/png" in data:
                png = data["image/png"]
                png = "".join(png) if isinstance(png, list) else png
                out.append(f"![figure](data:image/png;base64,{png.strip()})\n")
            elif "text/plain" in data:
                out.append("```text\n" + "".join(data["text/plain"]).rstrip() + "\n```\n")
    note = (f"*This page is `{NOTEBOOK}` as stored, with its outputs; the test suite runs it in a fresh "
            "kernel (`tests/test_notebook.py`).*\n")
    return out[0] + "\n" + note + "\n" + "\n".join(out[1:])


def on_files(files, config):
    from mkdocs.structure.files import File

    files.append(File.generated(config, PAGE, content=render()))
    root = Path(config["config_file_path"]).parent
    files.append(File.generated(config, NOTEBOOK_PAGE, content=render_notebook(root / NOTEBOOK)))
    return files


def on_page_markdown(markdown, page, config, files):
    """The hand-file reference must list every built-in hand (a new one without a row fails the build)."""
    if page.file.src_uri != "handfiles.md":
        return markdown
    import logging

    from cagekit.kinematics.handfile import builtin_hands
    from cagekit.spatial.handfile import builtin_spatial_hands

    log = logging.getLogger("mkdocs.hooks.cli_reference")
    for name in builtin_hands():
        if f"| `{name}` |" not in markdown:
            log.warning("handfiles.md: the built-in hand builtin:%s has no row in the table of built-in hands", name)
    for name in builtin_spatial_hands():
        if f"`{name}`" not in markdown:
            log.warning("handfiles.md: the built-in spatial hand spatial:%s is not listed", name)
    return markdown
