"""Where an operator model's choice comes from: log-odds of the expected value of a choice
argument against the function's other values, with the answer's reason and the event history
varied (issue #17: "find out why ... what the model attends to").

    .venv/bin/python benchmarks/choice_probe.py -m local/gemma3-270m+generalist3 \
        [--dataset datasets/heldout/sorter/sorter] [--function set_diverter] [--json out.json]

For every case of the dataset whose expected call has an enum argument (``set_diverter('continue')``),
the answer is written up to that argument's opening quote and the model's log-probability of
each declared value (its tokens and the closing quote) is read, greedy and without grammar, in
four conditions:

- reason ``model``: the model's own reason (its greedy answer, grammar on, as the runner asks);
- reason ``verdict``: the SOP program's reason for the case on the plant as it is now (a step's
  ``reason:`` template states the compared values and the verdict; else the step's text);
- history ``full``: the agent's whole window (``history_from: all``); ``task``: its window from
  the module's newest task event on (``history_from: task``), so earlier decisions of the same
  kind are not in view.

Log-odds > 0: the expected value is the likeliest. Prints a table per case and a summary per
condition (mean log-odds, the share of cases where the expected value wins); ``--json`` writes
both with the load average. Needs only the dataset and the model: nothing is trained.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shopfloor.bench.report import write_report  # noqa: E402
from shopfloor.calls import parse_and_bind  # noqa: E402
from shopfloor.dataset.evaluate import model_answerer, sop_program_answerer  # noqa: E402
from shopfloor.dataset.model import dataset_plant_file, read_dataset  # noqa: E402
from shopfloor.llm.backends import backend_for  # noqa: E402
from shopfloor.llm.local import local_model  # noqa: E402
from shopfloor.plant.loader import load_plant  # noqa: E402
from shopfloor.prompts import PromptRenderer  # noqa: E402


def choice_cases(cases, loaded, only: str | None):
    """(case, function, parameter, expected value, answer text up to the value) for each case
    whose expected call (bound to its module's functions) has a string enum argument."""
    out = []
    for case in cases:
        try:
            bound = parse_and_bind(case.expected or "", loaded.plant.modules[case.point.module].function_map)
        except Exception:
            continue
        fn = bound.function
        if only and fn.name != only:
            continue
        canonical = case.expected
        given = bound.as_dict()
        for p in fn.params:
            value = given.get(p.name)
            if p.enum and isinstance(value, str) and len(p.enum) > 1:
                at = canonical.find(f"'{value}'")
                if at >= 0:
                    out.append((case, fn, p, value, canonical[: at + 1]))
                break
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-m", "--model", required=True)
    ap.add_argument("--dataset", type=Path, default=ROOT / "datasets" / "heldout" / "sorter" / "sorter")
    ap.add_argument("--plant", type=Path, help="default: the plant the dataset's manifest names")
    ap.add_argument("--function", help="only calls of this function")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)

    loaded = load_plant(args.plant or dataset_plant_file(args.dataset))
    _, suites = read_dataset(args.dataset)
    cases = [c for _, cs in sorted(suites.items()) for c in cs]
    renderer = PromptRenderer(loaded)
    model = local_model(args.model.removeprefix("local/"))
    ask = model_answerer(loaded, backend_for(args.model), args.model, renderer=renderer)
    teacher = sop_program_answerer(loaded)
    probes = []
    for case, _fn, param, expected, head in choice_cases(cases, loaded, args.function):
        agent_id = case.point.agent or case.point.module
        histories = {
            name: loaded.plant.agent_window(agent_id, case.point.events, history_from=window)
            for name, window in (("full", "all"), ("task", "task"))
        }
        own_reason, got, _, _ = ask(case)
        verdict_reason = teacher(case)[0]
        row = {"id": case.id, "expected": case.expected, "got": got, "model_reason": own_reason}
        row["verdict_reason"] = verdict_reason
        for hname, events in histories.items():
            prefix, rest = renderer.operator_parts(agent_id, events, history=case.point.events)
            for rname, reason in (("model", own_reason or ""), ("verdict", verdict_reason or "")):
                answer = '{"reason":"' + reason.replace('"', "'") + '", "command":"' + head
                logp = model.continuation_logprobs(prefix, rest + answer, [f"{v}'" for v in param.enum])
                best_other = max(lp for v, lp in logp.items() if v != f"{expected}'")
                row[f"{hname}/{rname}"] = round(logp[f"{expected}'"] - best_other, 3)
        probes.append(row)
        print(
            f"{case.id}: expected {case.expected}, got {got}; "
            + ", ".join(f"{k} {row[k]:+.2f}" for k in row if "/" in k),
            flush=True,
        )
    conditions = [k for k in (probes[0] if probes else {}) if "/" in k]
    summary = {
        k: {
            "mean_log_odds": round(sum(p[k] for p in probes) / len(probes), 3),
            "expected_wins": sum(p[k] > 0 for p in probes),
            "n": len(probes),
        }
        for k in conditions
    }
    print("\ncondition (history/reason): mean log-odds of the expected value, cases it wins")
    for k, s in summary.items():
        print(f"  {k:14s} {s['mean_log_odds']:+.2f}  {s['expected_wins']}/{s['n']}")
    if args.json:
        write_report(
            args.json,
            {"model": args.model, "dataset": str(args.dataset), "summary": summary, "cases": probes},
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
