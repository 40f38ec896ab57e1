"""Write the build configuration _config.ci.yml from _config.yml (used by the Makefile).

    python tools/book_config.py [--no-solutions] > _config.ci.yml

--no-solutions  the book without the exercises' worked solutions (sphinx-exercise's
                ``hide_solutions: true``; `make book SOLUTIONS=0`, `make pdf SOLUTIONS=0`)

The file is written next to _config.yml so that its relative paths still hold. The edits are
textual, so _config.yml's comments and layout are kept; each edit checks that its anchor line
exists exactly once.
"""

from __future__ import annotations

import argparse
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def edit(text: str, anchor: str, replacement: str) -> str:
    lines = text.split("\n")
    hits = [i for i, line in enumerate(lines) if line == anchor]
    if len(hits) != 1:
        sys.exit(f"book_config.py: expected the line {anchor!r} once in _config.yml, "
                 f"found it {len(hits)} times")
    lines[hits[0]] = replacement
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--no-solutions", action="store_true")
    args = ap.parse_args(argv)
    text = (ROOT / "_config.yml").read_text(encoding="utf-8")
    if args.no_solutions:
        # the sphinx: config: block (the only "  config:" line of _config.yml)
        text = edit(text, "  config:", "  config:\n    hide_solutions: true")
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
