#!/usr/bin/env python3
"""Writes the table of contact sub-models in docs/method.md from the registration table.

The table (core/src/contact_models.cpp, ``clumpdem.contact_models()``) is the one source of
the sub-models' names, parameters, units, defaults and ranges; docs/method.md holds a copy
between the markers below, which this script rewrites (``--check``: exit 1 if it is stale;
tests/python/test_submodel_docs.py runs that).

    .venv/bin/python tools/contact_model_table.py          # rewrite docs/method.md
    .venv/bin/python tools/contact_model_table.py --check  # compare only
"""
from __future__ import annotations

import math
import pathlib
import sys

import clumpdem as cd

BEGIN = "<!-- contact-models-table: written by tools/contact_model_table.py -->"
END = "<!-- end of contact-models-table -->"
DOC = pathlib.Path(__file__).resolve().parent.parent / "docs" / "method.md"


def number(x: float) -> str:
    if x is None:
        return "—"
    if math.isinf(x):
        return "inf"
    return f"{x:g}"


def table() -> str:
    rows = ["| kind | model | what it does | history | parameters (unit, default, range) | source |",
            "|---|---|---|---|---|---|"]
    for m in cd.contact_models():
        params = []
        several = sum(p["required"] for p in m["parameters"]) > 1
        for p in m["parameters"]:
            lo = "(" if p["min_open"] else "["
            rng = f"{lo}{number(p['min'])}, {number(p['max'])}{']' if not math.isinf(p['max']) else ')'}"
            unit = "" if p["unit"] == "1" else f" {p['unit']}"
            req = (", one of these required" if several else ", required") if p["required"] else ""
            params.append(f"`{p['name']}`{unit}, {number(p['default'])}, {rng}{req}")
        rows.append(f"| {m['kind']} | `{m['name']}` | {m['description']} | {m['history']} | "
                    f"{'; '.join(params) if params else '—'} | {m['source'] or '—'} |")
    return "\n".join(rows)


def main() -> int:
    text = DOC.read_text()
    if BEGIN not in text or END not in text:
        print(f"{DOC}: markers not found", file=sys.stderr)
        return 1
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    new = f"{head}{BEGIN}\n{table()}\n{END}{tail}"
    if "--check" in sys.argv:
        if new != text:
            print(f"{DOC}: the sub-model table is stale; run tools/contact_model_table.py", file=sys.stderr)
            return 1
        return 0
    DOC.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
