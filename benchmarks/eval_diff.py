"""Case by case, what changed between two ``generalist_eval.py --json`` reports (issue #17).

    .venv/bin/python benchmarks/eval_diff.py BEFORE.json AFTER.json [-m MODEL_BEFORE] [-M MODEL_AFTER] [--json out.json]

For every group both reports hold, pairs the cases by id and counts those fixed (wrong before,
right after, lenient), broken (the other way) and the same; prints one line per changed case
(id, expected, the answer before and after, the reason after). Without ``-m``/``-M`` each
report's first model is taken. Two reports of different case selections (other limits or
seeds) pair only their common ids, and the line says how many were unpaired.

Each group also carries ``p_exact``: the two-sided exact McNemar (sign) test on the changed
cases. Under "the two models are equally good here", each changed case is as likely fixed as
broken, so ``+2 -7`` on 92 cases (p = 0.18) is not yet evidence that one is better; 0 -9 is
(p = 0.004). Two runs of one recipe with another seed give the spread a difference has to clear.
"""

from __future__ import annotations

import argparse
import json
import sys
from math import comb
from pathlib import Path


def _cases(report: dict, model: str | None) -> tuple[str, dict[str, dict[str, dict]]]:
    model = model or report["models"][0]
    out: dict[str, dict[str, dict]] = {}
    for group, by_model in report.get("groups", {}).items():
        if model not in by_model:
            continue
        out[group] = {c["id"]: c for rep in by_model[model] for c in rep["cases"]}
    if not out:
        raise SystemExit(f"no groups for model {model!r}; the report holds {', '.join(report['models'])}")
    return model, out


def sign_test(fixed: int, broken: int) -> float:
    """Two-sided exact McNemar p-value: the chance of a split at least this uneven of
    ``fixed + broken`` changed cases, were each as likely fixed as broken (1.0 with none)."""
    n, k = fixed + broken, min(fixed, broken)
    if n == 0:
        return 1.0
    return min(1.0, 2 * sum(comb(n, i) for i in range(k + 1)) / 2**n)


def diff(before: dict, after: dict, model_before: str | None = None, model_after: str | None = None) -> dict:
    """Per group of both reports: n paired, fixed, broken, the lenient accuracy either side, the changed cases."""
    mb, a = _cases(before, model_before)
    ma, b = _cases(after, model_after)
    groups = {}
    for group in [g for g in a if g in b]:
        ids = sorted(set(a[group]) & set(b[group]))
        changed = []
        for i in ids:
            x, y = a[group][i], b[group][i]
            if bool(x["lenient"]) != bool(y["lenient"]):
                changed.append(
                    {
                        "id": i,
                        "change": "fixed" if y["lenient"] else "broken",
                        "expected": y.get("expected"),
                        "before": x.get("got"),
                        "after": y.get("got"),
                        "reason_after": y.get("reason"),
                    }
                )
        n = len(ids)
        fixed = sum(c["change"] == "fixed" for c in changed)
        broken = len(changed) - fixed
        groups[group] = {
            "n": n,
            "unpaired": len(set(a[group]) ^ set(b[group])),
            "before": sum(bool(a[group][i]["lenient"]) for i in ids) / n if n else None,
            "after": sum(bool(b[group][i]["lenient"]) for i in ids) / n if n else None,
            "fixed": fixed,
            "broken": broken,
            "p_exact": round(sign_test(fixed, broken), 4),
            "changed": changed,
        }
    return {"before": mb, "after": ma, "groups": groups}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("before", type=Path)
    ap.add_argument("after", type=Path)
    ap.add_argument("-m", "--model-before")
    ap.add_argument("-M", "--model-after")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    load = lambda p: json.loads(p.read_text(encoding="utf-8"))  # noqa: E731
    result = diff(load(args.before), load(args.after), args.model_before, args.model_after)
    print(f"before: {result['before']}  after: {result['after']}")
    for group, g in result["groups"].items():
        pct = lambda v: "-" if v is None else f"{v:.1%}"  # noqa: E731
        extra = f", {g['unpaired']} unpaired" if g["unpaired"] else ""
        print(
            f"{group:<14}{g['n']:>4} cases  {pct(g['before']):>7} -> {pct(g['after']):>7}  +{g['fixed']} -{g['broken']}  p={g['p_exact']:.3g}{extra}"
        )
        for c in g["changed"]:
            print(f"    {c['change']:<7}{c['id']}: expected {c['expected']}; {c['before']} -> {c['after']}")
            if c["reason_after"]:
                print(f"           reason: {str(c['reason_after'])[:160]}")
    if args.json:
        args.json.write_text(json.dumps(result, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
