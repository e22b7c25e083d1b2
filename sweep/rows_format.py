"""The per-point rows of ``run`` and ``compare`` as an aligned table, CSV or JSON."""

from __future__ import annotations

import csv
import io
import json
import math


def _num(x) -> str:
    if isinstance(x, float):
        return "nan" if math.isnan(x) else f"{x:.4g}"
    return str(x)


def format_rows(rows: list[dict], fmt: str, metric: str | None = None) -> str:
    """Rows as an aligned table, CSV or JSON."""
    if fmt == "json":
        return json.dumps(rows, indent=2, default=float)
    if not rows:
        return "" if fmt == "csv" else "(no sweep points)"
    keys = list(dict.fromkeys(k for r in rows for k in r))
    if fmt == "csv":
        buffer = io.StringIO()
        writer = csv.DictWriter(buffer, fieldnames=keys)
        writer.writeheader()
        writer.writerows(rows)
        return buffer.getvalue().rstrip("\n")
    stats = [k[: -len("_median")] for k in keys if k.endswith("_median")]
    header = ["point", "trials"] + [f"{s} median [q25, q75]" for s in stats]
    lines = []
    for r in rows:
        line = [
            str(r["point"]),
            f"{r['trials']}/{r['of']}" + (f" ({r['failed']} failed)" if r["failed"] else ""),
        ]
        for s in stats:
            med, q25, q75 = (_num(r.get(f"{s}_{q}")) for q in ("median", "q25", "q75"))
            line.append(f"{med} [{q25}, {q75}]")
        lines.append(line)
    widths = [max(len(h), *(len(x[i]) for x in lines)) for i, h in enumerate(header)]
    fmt_line = lambda cells: "  ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True))  # noqa: E731
    out = [fmt_line(header), fmt_line(["-" * w for w in widths])]
    out += [fmt_line(x) for x in lines]
    return "\n".join(out)
