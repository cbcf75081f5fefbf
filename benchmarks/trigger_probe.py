"""Does the operator model read the event a step waits for? Log-odds of a step's answer against
the idle answer, with that one event in the log and without it (issue #17: "find out why ...
what the model attends to").

    .venv/bin/python benchmarks/trigger_probe.py -m local/gemma3-270m+generalist16 \
        --dataset datasets/heldout/divert/divert_101 [--dataset ...] [--sop-calls] [--json out.json]

For every act-or-wait contrast of the datasets (:mod:`shopfloor.dataset.pairs`, all splits: an
SOP case whose call answers a plant event, the same log cut just before that event where the
SOP program waits, and where the event came right after the task, the log with it moved
before the task), two whole answers are scored under the model, greedy and without grammar,
in the runtime's answer layout (``{"reason":"...", "command":"..."}`` and EOS excluded): the
act case's (its SOP reason and call) and the wait case's (the program's reason and the idle
call). On each log:

    log-odds = log P(act answer | log) - log P(wait answer | log)

It should be > 0 on the act log and on the early log (the event is there), < 0 on the wait log
(it is not). ``shift`` = log-odds(act) - log-odds(wait) is how far the one event moves the
answer: near 0, the model answers from the rest of the prompt (the task, the SOP's order), not
from the event. ``early_shift`` = log-odds(early) - log-odds(wait) is the same for the event
before the task: the two logs differ by that one line. The answers are the teacher's, so the figures do not depend on what the model
would write. Prints one line per contrast and a summary per group (``--dataset`` repeated, or
``--dataset GROUP=DIR``; the contrasts on edited SOP steps again as ``GROUP edited``), and ``--json`` writes both with the load average. Nothing is trained.
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shopfloor.bench.report import write_report  # noqa: E402
from shopfloor.dataset.model import dataset_plant_file, read_dataset  # noqa: E402
from shopfloor.dataset.pairs import contrasts  # noqa: E402
from shopfloor.finetune.data import completion_text  # noqa: E402
from shopfloor.llm.local import local_model  # noqa: E402
from shopfloor.plant.loader import load_plant  # noqa: E402
from shopfloor.prompts import PromptRenderer  # noqa: E402

HEAD = '{"reason":"'


def _group_arg(text: str) -> tuple[str, Path]:
    name, sep, path = text.partition("=")
    return (name, Path(path)) if sep else (Path(text).name, Path(text))


def summarize(rows: list[dict]) -> dict:
    out: dict = {"n": len(rows)}
    for key, want in (("act", 1), ("wait", -1), ("early", 1), ("shift", 1), ("early_shift", 1)):
        values = [r[key] for r in rows if r.get(key) is not None]
        if values:
            out[key] = {
                "mean": round(statistics.fmean(values), 3),
                "median": round(statistics.median(values), 3),
                "right": sum(v * want > 0 for v in values),
                "n": len(values),
            }
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-m", "--model", required=True, help="local/<base>+<name>")
    ap.add_argument("--dataset", type=_group_arg, action="append", required=True, help="DIR or GROUP=DIR")
    ap.add_argument("--sop-calls", action="store_true", help="render with the operator option sop_calls")
    ap.add_argument(
        "--latest-plant-event", action="store_true", help="render with the operator option latest_plant_event"
    )
    ap.add_argument("--limit", type=int, default=0, help="at most this many contrasts per dataset, seeded (0: all)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    if not args.model.startswith("local/"):
        ap.error("the probe reads the embedded model's logits: -m local/<base>+<name>")
    model = local_model(args.model.removeprefix("local/"))
    rows: dict[str, list[dict]] = {}
    t0 = time.perf_counter()
    for group, d in args.dataset:
        loaded = load_plant(dataset_plant_file(d))
        options = {
            k: True for k, on in (("sop_calls", args.sop_calls), ("latest_plant_event", args.latest_plant_event)) if on
        }
        if options:
            loaded.plant.set_operator_options(**options)
        renderer = PromptRenderer(loaded)
        _, suites = read_dataset(d)
        cases = [c for _, cs in sorted(suites.items()) for c in cs]
        found = list(contrasts(cases, loaded))
        if args.limit and len(found) > args.limit:
            found = sorted(random.Random(args.seed).sample(found, args.limit), key=lambda x: x.act.id)
        for x in found:
            agent_id = x.act.point.agent or x.act.point.module
            answers = {
                "act": completion_text(x.act.reason or "", x.act.expected or "")[len(HEAD) :],
                "wait": completion_text(x.wait.reason or "", x.wait.expected or "")[len(HEAD) :],
            }
            row: dict = {"dataset": d.name, "id": x.act.id, "act_call": x.act.expected, "wait_call": x.wait.expected}
            row["edited_step"] = x.act.tags.get("edited_step")
            for name, case in (("act", x.act), ("wait", x.wait), ("early", x.early)):
                if case is None:
                    row[name] = None
                    continue
                events = loaded.plant.agent_window(agent_id, case.point.events)
                prefix, rest = renderer.operator_parts(agent_id, events, history=case.point.events)
                logp = model.continuation_logprobs(prefix, rest + HEAD, list(answers.values()))
                row[name] = round(logp[answers["act"]] - logp[answers["wait"]], 3)
            row["shift"] = round(row["act"] - row["wait"], 3)
            row["early_shift"] = round(row["early"] - row["wait"], 3) if row["early"] is not None else None
            rows.setdefault(group, []).append(row)
            print(
                f"{group} {x.act.id}: {x.act.expected} | act {row['act']:+.2f} wait {row['wait']:+.2f}"
                + (f" early {row['early']:+.2f}" if row["early"] is not None else "")
                + f" shift {row['shift']:+.2f}",
                flush=True,
            )
    summary = {g: summarize(r) for g, r in rows.items()}
    for g, r in rows.items():  # the contrasts on an SOP step an edit changed (lab_retime, lab_reorder)
        edited = [x for x in r if x["edited_step"] == "yes"]
        if edited:
            summary[f"{g} edited"] = summarize(edited)
    print(f"\n{args.model}: mean log-odds of the step's answer against the idle one (cases on the right side)")
    for g, s in summary.items():
        cells = [
            f"{k} {s[k]['mean']:+.2f} ({s[k]['right']}/{s[k]['n']})"
            for k in ("act", "wait", "early", "shift", "early_shift")
            if k in s
        ]
        print(f"  {g:<14} n={s['n']:<3} " + "  ".join(cells))
    if args.json:
        write_report(
            args.json,
            {
                "model": args.model,
                "sop_calls": args.sop_calls,
                "latest_plant_event": args.latest_plant_event,
                "summary": summary,
                "cases": rows,
            },
            started=t0,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
