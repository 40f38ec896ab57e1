"""The package page's module table (book/package.md, "Which module holds which part of the
thesis") names only what exists: every name of a row is public in one of the modules that row
names."""
from __future__ import annotations

import importlib
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[2]


def table_rows() -> list[tuple[list[str], list[str]]]:
    text = (ROOT / "book" / "package.md").read_text(encoding="utf-8")
    start = text.index("| thesis | module | main names |")
    rows = []
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        modules, names = line.split("|")[2:4]
        rows.append((re.findall(r"`(worldmodel[\w.]*)`", modules),
                     [n.split(".")[0] for n in re.findall(r"`([\w.]+)`", names)]))
    return rows


def test_the_table_has_rows():
    rows = table_rows()
    assert len(rows) > 20 and all(mods and names for mods, names in rows)


def test_every_name_of_the_table_exists_in_its_row_modules():
    missing = []
    for mods, names in table_rows():
        loaded = [importlib.import_module(m) for m in mods]
        for n in names:
            if not any(n in getattr(m, "__all__", ()) for m in loaded):
                missing.append(f"{n} (row of {', '.join(mods)})")
    assert not missing, missing
