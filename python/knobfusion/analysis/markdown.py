"""Tiny Markdown helpers for the reports (pandas' to_markdown needs the tabulate package)."""
from __future__ import annotations


def cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        if value != value:  # NaN
            return ""
        if value == 0 or 1e-3 <= abs(value) < 1e5:
            return f"{value:.3f}".rstrip("0").rstrip(".") if value != int(value) else f"{value:g}"
        return f"{value:.2e}"
    return str(value).replace("|", "\\|")


def table(headers, rows) -> str:
    lines = ["| " + " | ".join(map(str, headers)) + " |",
             "|" + "|".join("---" for _ in headers) + "|"]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def coef(value: float) -> str:
    return f"{value:+.3f}" if abs(value) >= 5e-4 else f"{value:+.1e}"
