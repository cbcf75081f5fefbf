"""Scores of an answer against a test case: command correctness (strict and lenient) and
reason similarity; plus the table of a run split all / sop / unexpected."""

from __future__ import annotations

import re

from shopfloor.calls import calls_equal, calls_match_lenient

_WORD = re.compile(r"[a-z0-9_]+")


def strict(got: str | None, expected: str, functions) -> bool:
    return bool(got) and calls_equal(got, expected, functions)


def lenient(got: str | None, expected: str, functions) -> bool:
    return bool(got) and calls_match_lenient(got, expected, functions)


def reason_similarity(got: str | None, reference: str) -> float:
    """Token F1 between a reason and the reference reason (0..1)."""
    a = _WORD.findall((got or "").lower())
    b = _WORD.findall((reference or "").lower())
    if not a or not b:
        return 0.0
    common = 0
    pool = list(b)
    for w in a:
        if w in pool:
            pool.remove(w)
            common += 1
    if not common:
        return 0.0
    p, r = common / len(a), common / len(b)
    return round(2 * p * r / (p + r), 4)


def summarize(cases: list[dict]) -> dict:
    def block(rows: list[dict]) -> dict:
        n = len(rows)
        plaus = [r["plausibility"] for r in rows if r.get("plausibility") is not None]
        return {
            "n": n,
            "strict": round(sum(r["strict"] for r in rows) / n, 4) if n else None,
            "lenient": round(sum(r["lenient"] for r in rows) / n, 4) if n else None,
            "plausibility": round(sum(plaus) / len(plaus), 3) if plaus else None,
            "reason_similarity": round(sum(r.get("reason_similarity", 0) for r in rows) / n, 4) if n else None,
        }

    return {
        "overall": block(cases),
        "sop": block([c for c in cases if c["type"] == "sop"]),
        "unexpected": block([c for c in cases if c["type"] == "unexpected"]),
    }
