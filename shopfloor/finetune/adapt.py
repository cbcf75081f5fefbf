"""``shopfloor adapt PLANT``: from a plant file to an operator model for it, in one command.

Stages, each recorded in ``<work>/state.json`` when it completes (a killed run goes on
from the first stage not done; a stage cut off part-way runs again from its start):

1. ``spec``: the generator spec (``--spec``, else ``plants/generators/<plant>.yaml`` next to
   the plant, else one derived from the plant by :func:`shopfloor.dataset.derive.derive_spec`);
2. ``data``: scenarios drawn from it, run on the twin in lockstep with every agent answered
   by the SOP teacher, every decision point recorded (``shopfloor dataset generate``);
3. ``heldout``: fresh scenarios drawn with another seed and labelled the same way, the first
   ones covering every fault kind, balanced as ``shopfloor dataset generate`` balances: never
   trained on. The data's test split alone is a few suites of one recipe (the bottling line's
   had 23 cases, 1 of them unexpected; its adapter scored 100 % there and 78.3 % on 23 fresh
   cases with 7 faults), so the evaluation adds these;
4. ``train``: a LoRA trained from the start model (its adapter, else a fresh one) on the
   train cases, with ``--train-limit`` on a seeded sample of them drawn from every scenario,
   faults at the spec's unexpected ratio and "nothing to do" points at a quarter
   (:meth:`Adapter.train_selection`);
5. ``check``: the first round's model (embedded, grammar on, as deployed) answers the data's
   validation suites (never trained on, and neither of the held-out sets that report and decide
   the install). At ``--target`` or better (95 % by default) it is kept as it is: no on-policy
   round and no retraining. On the bottling line the first round scored 97.2 % on fresh held-out
   cases and the retraining the on-policy round asked for would have added some 40 minutes;
6. ``onpolicy``: the trained model acts on new scenarios, the teacher labels every state it
   reaches, each wrong answer kept (DAgger with intervention); skipped when the check passed, or
   when with ``--budget`` the on-policy round, the retraining and the evaluation would not fit in
   the minutes left;
7. ``retrain``: training goes on on those mistakes with replay of the first data (skipped
   when the learner was right at ``retrain_below`` or more of the points it reached, 98 % by
   default: on the heat-treatment line the first round was wrong at 1 of 97, and the 25
   minutes of retraining had nothing left to fix);
8. ``evaluate``: the held-out cases (the data's test split and the fresh scenarios, suites
   never trained on) answered by the SOP program, the start model and the new model (greedy,
   grammar on); each set is a row of the card, the two together decide;
9. ``install``: the new model is copied into ``models/`` and set as the plant's default
   model (``models: default:``) only if it beats the start model on all held-out cases, and
   the plant's current default too where that is another fine-tuned model of the same base
   and prompt layout (an earlier run's: evaluated beside them).

A start model trained for a prompt layout (its card's ``data.operator_options``, e.g.
``sop_calls: true`` from ``shopfloor finetune --sop-calls``) is adapted in that layout: every
stage renders the plant's operators with those options, the new model's card records them, and
``install`` writes them onto the plant file's operators with the model.

Time: every stage reports progress on stderr, and after each one the time left is estimated
from the rates measured so far in this run (scenarios per second, seconds per prompt token of
a training example, per evaluated case), else the last runs' on this machine, else defaults
measured on two CPU cores.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import yaml

from shopfloor.hashing import digest
from shopfloor.llm.catalog import check_name, models_dir, split_model_name, trained_layout
from shopfloor.plant.loader import LoadedPlant, load_plant

STAGES = ("spec", "data", "heldout", "train", "check", "onpolicy", "retrain", "evaluate", "install")
STATE_FILE = "state.json"

#: Rates before this run has measured its own (two busy CPU cores, Gemma 3 270M).
DEFAULT_RATES = {
    "scenario_s": 1.0,  # one scenario on the twin with the SOP teacher
    "learner_scenario_s": 60.0,  # one scenario with the learner acting (an LLM call per decision)
    # one training example (LoRA, tail logits) on CPU: fp32 where the CPU has no native bf16,
    # 7-15 s measured on two cores for 1,200-1,500-token examples (3.5 s was a bf16 figure)
    "train_example_s": 10.0,
    "eval_case_s": 2.5,  # one evaluated case, embedded model
    "load_s": 60.0,  # loading and dequantizing the base for training, converting the adapter
}
#: Rates with no default: used only once a run has measured them (seconds per prompt token of a
#: training example; see :meth:`Adapter.prompt_tokens`).
MEASURED_ONLY = {"train_token_s"}
RATES_ENV = "SHOPFLOOR_ADAPT_RATES"


def machine_rates_path() -> Path:
    """Where the rates measured by adapt runs on this machine are kept (``$SHOPFLOOR_ADAPT_RATES``,
    else ``~/.cache/shopfloor/adapt_rates.json``): a new run's estimate starts from them."""
    raw = os.environ.get(RATES_ENV)
    return Path(raw) if raw else Path.home() / ".cache" / "shopfloor" / "adapt_rates.json"


def machine_rates() -> dict[str, float]:
    """The rates the last runs on this machine measured ({} when none, or unreadable)."""
    try:
        raw = json.loads(machine_rates_path().read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if not isinstance(raw, dict):
        return {}
    known = set(DEFAULT_RATES) | MEASURED_ONLY
    return {k: float(v) for k, v in raw.items() if k in known and isinstance(v, int | float) and v > 0}


def remember_rates(rates: dict[str, float]) -> None:
    """Keep a run's measured rates for the next run's estimate (a cache: failures are ignored)."""
    if not rates:
        return
    path = machine_rates_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps(machine_rates() | rates, indent=2, sort_keys=True) + "\n", encoding="utf-8")
        tmp.replace(path)
    except OSError:
        pass


class AdaptError(RuntimeError):
    """A plant or option ``adapt`` cannot work with; the message says what to change."""


@dataclass
class AdaptConfig:
    plant: Path
    start: str  # model string the adapter starts from (local/<base>[+NAME])
    name: str  # the new model's name (models/<name>)
    work: Path
    spec: Path | None = None
    scenarios: int = 60
    onpolicy_scenarios: int = 16
    seed: int = 0
    device: str = "cpu"
    epochs: int = 1
    lr: float | None = None
    max_tokens: int = 2500
    train_limit: int | None = None
    replay: int = 120  # first-round train cases replayed in the on-policy round
    eval_limit: int | None = None  # per held-out set: the test split, the fresh scenarios
    test_scenarios: int = 16  # fresh scenarios for the held-out evaluation (0: the test split alone)
    install: bool = True
    onpolicy: bool = True
    # The on-policy accuracy at or above which the retrain stage is skipped (1.0: retrain on any mistake).
    retrain_below: float = 0.98
    # The first round's validation score at which it is kept without an on-policy round (above 1: never).
    target: float = 0.95
    # Minutes of stages the whole run may take (None: no limit): the on-policy round and the
    # retraining are skipped when, by the estimates, they and the evaluation would not fit.
    budget_min: float | None = None

    def key(self) -> str:
        """What a resumed run must share with the run it goes on from."""
        d = asdict(self)
        # What only the held-out evaluation uses: a run goes on with other values (and runs made
        # before the fresh scenarios existed stay resumable).
        # The first round's gate too: the stages it skips or runs are decided when they start.
        for k in ("install", "eval_limit", "test_scenarios", "target", "budget_min"):
            d.pop(k)
        return digest(json.dumps(d, sort_keys=True, default=str))


@dataclass
class AdaptState:
    config_key: str
    done: dict[str, dict] = field(default_factory=dict)  # stage → what it produced
    rates: dict[str, float] = field(default_factory=dict)

    @classmethod
    def load(cls, work: Path, key: str, restart: bool = False) -> AdaptState:
        path = work / STATE_FILE
        if path.is_file() and not restart:
            raw = json.loads(path.read_text(encoding="utf-8"))
            if raw.get("config_key") != key:
                raise AdaptError(
                    f"{work} holds a run with other options ({path}); use the same options to go on, "
                    "--restart to start over there, or another --work"
                )
            return cls(raw["config_key"], raw.get("done", {}), raw.get("rates", {}))
        return cls(key)

    def save(self, work: Path) -> None:
        work.mkdir(parents=True, exist_ok=True)
        tmp = work / (STATE_FILE + ".tmp")
        tmp.write_text(json.dumps(asdict(self), indent=2, default=str) + "\n", encoding="utf-8")
        tmp.replace(work / STATE_FILE)
        remember_rates(self.rates)

    def rate(self, name: str) -> float:
        """This run's measured rate, else the last runs' on this machine, else the default."""
        if name in self.rates:
            return self.rates[name]
        return machine_rates().get(name, DEFAULT_RATES[name])

    def measured(self, name: str) -> float | None:
        """A rate this run or an earlier one on this machine measured; None when none did."""
        return self.rates.get(name, machine_rates().get(name))


def default_spec_path(plant: Path) -> Path | None:
    """``plants/generators/<plant file stem>.yaml`` beside the plant file, when there is one."""
    candidate = Path(plant).resolve().parent / "generators" / f"{Path(plant).stem}.yaml"
    return candidate if candidate.is_file() else None


def set_default_model(plant_file: Path, model: str) -> str:
    """Set ``models: default:`` of a plant file to ``model``, keeping the rest of the text
    (comments, order) as it is; returns the model it had before (or "")."""
    text = Path(plant_file).read_text(encoding="utf-8")
    lines = text.splitlines(keepends=True)
    start = next((i for i, ln in enumerate(lines) if re.match(r"^models:\s*(#.*)?$", ln)), None)
    before = ""
    if start is None:
        block = f"models:\n  default: {model}\n\n"
        at = next((i for i, ln in enumerate(lines) if re.match(r"^modules:", ln)), len(lines))
        lines.insert(at, block)
    else:
        i = start + 1
        found = None
        while i < len(lines) and (lines[i].startswith((" ", "\t")) or not lines[i].strip()):
            m = re.match(r"^(\s+)default:\s*(\S+)(.*)$", lines[i].rstrip("\n"))
            if m:
                found = i
                before = m.group(2)
                lines[i] = f"{m.group(1)}default: {model}{m.group(3)}\n"
                break
            i += 1
        if found is None:
            lines.insert(start + 1, f"  default: {model}\n")
    new = "".join(lines)
    Path(plant_file).write_text(new, encoding="utf-8")
    raw = yaml.safe_load(new)
    if not isinstance(raw, dict) or raw.get("models", {}).get("default") != model:
        Path(plant_file).write_text(text, encoding="utf-8")
        raise AdaptError(f"{plant_file}: could not set models: default: {model} (the file is left as it was)")
    return before


#: The held-out split the data stage asks for: this share of the cases, and at least this many.
MIN_TEST_SHARE = 0.05
MIN_TEST_CASES = 20
#: SOP-step cases kept per scenario drawn, however few alerts the faults led to (see ``balance``).
MIN_SOP_PER_SCENARIO = 6
#: The share of the first round's sample taken from "nothing to do" points (as many as there are, up
#: to this): the learner's on-policy mistakes were nearly all acts where the SOP says to wait
#: (bottling: 49 of 50, the sorter: 22 of 22), and the data hold such points at 12-13%.
IDLE_SHARE = 0.25
#: The held-out scenarios' seed is the run's seed plus this (the on-policy round's adds 100,000).
HELDOUT_SEED = 200_000


def _yaml_scalar(value) -> str:
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip())


def set_operator_options_in_file(plant_file: Path, options: dict) -> dict[str, dict]:
    """Set ``options`` on every operator agent of a plant file, keeping the rest of the text
    (comments, order, anchors) as it is; returns, per operator, the values it had before.

    An agent written as a block gets a line per option (or its line replaced); one written as a
    one-line flow mapping (``name: {role: operator, ...}``, also on the line after an anchor)
    gets ``, key: value`` before its closing brace (or its value replaced). The result is
    checked by loading it; where that fails the file is left as it was and :class:`AdaptError`
    says what to add by hand."""
    if not options:
        return {}
    text = Path(plant_file).read_text(encoding="utf-8")
    raw = yaml.safe_load(text)
    agents: dict = (raw.get("agents") if isinstance(raw, dict) else None) or {}
    operators = [a for a, v in agents.items() if isinstance(v, dict) and v.get("role") == "operator"]
    before = {a: {k: agents[a][k] for k in options if k in agents[a]} for a in operators}
    lines = text.splitlines(keepends=True)
    top = next((i for i, ln in enumerate(lines) if re.match(r"^agents:\s*(#.*)?$", ln)), None)
    if not operators:
        return before
    if top is None:
        raise AdaptError(
            f"{plant_file}: its agents are not a block (`agents:` on a line of its own); set "
            + ", ".join(f"{k}: {_yaml_scalar(v)}" for k, v in options.items())
            + " on each operator agent by hand"
        )
    end = next((i for i in range(top + 1, len(lines)) if re.match(r"^[^\s#]", lines[i])), len(lines))
    inserts: list[tuple[int, str]] = []  # (line index, text inserted before it)
    for aid in operators:
        head = next((i for i in range(top + 1, end) if re.match(rf"^\s+{re.escape(aid)}:(\s|$)", lines[i])), None)
        if head is None:
            continue
        stop = next(
            (i for i in range(head + 1, end) if lines[i].strip() and _indent(lines[i]) <= _indent(lines[head])), end
        )
        body = [i for i in range(head + 1, stop) if lines[i].strip() and not lines[i].lstrip().startswith("#")]
        value = re.sub(r"^\s+\S+:\s*(&\S+\s*)?", "", lines[head].split("#", 1)[0]).strip()
        flow = head if value.startswith("{") else (body[0] if not value and len(body) == 1 else None)
        if flow is not None:
            line = lines[flow].rstrip("\n")
            for key, v in options.items():
                pattern = rf"([{{,]\s*){re.escape(key)}:\s*[^,}}]*"
                if re.search(pattern, line):
                    setting = f"{key}: {_yaml_scalar(v)}".replace("\\", "\\\\")
                    line = re.sub(pattern, r"\g<1>" + setting, line, count=1)
                else:
                    cut = line.rfind("}")
                    line = f"{line[:cut]}, {key}: {_yaml_scalar(v)}{line[cut:]}" if cut >= 0 else line
            lines[flow] = line + "\n"
            continue
        if not body:
            continue
        indent = lines[body[0]][: _indent(lines[body[0]])]
        for key, v in options.items():
            have = next((i for i in body if re.match(rf"^{re.escape(indent)}{re.escape(key)}:", lines[i])), None)
            if have is not None:
                lines[have] = f"{indent}{key}: {_yaml_scalar(v)}\n"
            else:
                inserts.append((body[-1] + 1, f"{indent}{key}: {_yaml_scalar(v)}\n"))
    for at, line in sorted(inserts, key=lambda e: e[0], reverse=True):
        lines.insert(at, line)
    edited = "".join(lines)
    try:
        check = yaml.safe_load(edited)
        ok = all(all(check["agents"][a].get(k) == v for k, v in options.items()) for a in operators) and {
            k: v for k, v in check.items() if k != "agents"
        } == {k: v for k, v in raw.items() if k != "agents"}
    except (yaml.YAMLError, KeyError, TypeError, AttributeError):
        ok = False
    if not ok:
        wanted = ", ".join(f"{k}: {_yaml_scalar(v)}" for k, v in options.items())
        raise AdaptError(
            f"{plant_file}: could not set {wanted} on its operators ({', '.join(operators)}); the file is left as "
            "it was: add it to each operator agent by hand"
        )
    Path(plant_file).write_text(edited, encoding="utf-8")
    return before


def _fmt(seconds: float) -> str:
    seconds = max(0, int(seconds))
    return f"{seconds // 60} min {seconds % 60:02d} s" if seconds >= 60 else f"{seconds} s"


class Adapter:
    """One ``shopfloor adapt`` run (see the module docstring)."""

    def __init__(self, config: AdaptConfig, *, restart: bool = False, log: Callable[[str], None] | None = None) -> None:
        self.config = config
        self.work = Path(config.work)
        self.log = log or (lambda msg: print(msg, flush=True))
        check_name(config.name)
        self.loaded: LoadedPlant = load_plant(Path(config.plant))
        base, start_name = split_model_name(config.start)
        self.base = base
        self.start_name = start_name
        self.start_dir = models_dir() / start_name if start_name else None
        if self.start_dir is not None and not (self.start_dir / "adapter.gguf").is_file():
            raise AdaptError(f"start model {config.start!r}: no adapter at {self.start_dir / 'adapter.gguf'}")
        self.repo_models = models_dir()
        # The prompt layout the start model was trained for: every stage renders it.
        self.operator_options = trained_layout(start_name) if start_name else {}
        if self.operator_options:
            try:
                self.loaded.plant.set_operator_options(**self.operator_options)
            except ValueError as exc:
                raise AdaptError(f"start model {config.start!r}: {exc}") from None
        self.state = AdaptState.load(self.work, config.key(), restart)
        self.t0 = time.monotonic()
        self.incumbent, self.incumbent_dir = self._incumbent()
        self._tokens: float | None = None

    def prompt_tokens(self) -> float | None:
        """Mean tokens of the operator prompts of (up to 40 of) the data's train cases, as the
        stages render them (the base's own tokenizer; characters / 3.5 without it); None before
        the data stage. A training example's time goes with its length: 7.8 and 8.5 ms a token
        measured for the sorter's and the bottling line's examples (1,086 and 1,451 prompt tokens,
        8.5 and 12.4 s an example): bottling's first round, estimated from the sorter's rate per
        example, was a third short (21 min for 31); by its rate per token, 9 % short."""
        if self._tokens is not None:
            return self._tokens
        import random

        from shopfloor.prompts import PromptRenderer

        data = self.work / "data"
        if not (data / "manifest.json").is_file():
            return None
        cases = _split_cases(_suites(data), "train")
        if not cases:
            return None
        sample = random.Random(self.config.seed).sample(cases, min(40, len(cases)))
        renderer = PromptRenderer(self.loaded)
        texts = []
        for case in sample:
            agent_id = case.point.agent or case.point.module
            events = self.loaded.plant.agent_window(agent_id, case.point.events)
            prefix, rest = renderer.operator_parts(agent_id, events, history=case.point.events)
            texts.append(prefix + rest)
        try:
            from shopfloor.finetune.tokenization import LlamaCppTokenizer
            from shopfloor.llm.catalog import resolve_local_model

            tok = LlamaCppTokenizer(resolve_local_model(self.base).gguf)
            try:
                total = sum(len(tok.encode(t)) for t in texts)
            finally:
                tok.close()
        except Exception:  # no embedded runtime or base file: an estimate, not a failure
            total = round(sum(len(t) for t in texts) / 3.5)
        self._tokens = total / len(texts)
        return self._tokens

    def example_s(self) -> float:
        """Seconds a training example is expected to take: by the prompt length where a rate per
        token was measured (this run or an earlier one here), else per example."""
        per_token, tokens = self.state.measured("train_token_s"), self.prompt_tokens()
        if per_token and tokens:
            return per_token * tokens
        return self.state.rate("train_example_s")

    def _incumbent(self) -> tuple[str | None, Path | None]:
        """The plant's current default model where it is another fine-tuned model of this base,
        trained for the same prompt layout (an earlier adapt run's): the new model must beat it
        too to replace it. (None, None) otherwise."""
        current = (self.loaded.plant.models or {}).get("default") or ""
        if not current.startswith("local/") or current == self.config.start:
            return None, None
        try:
            base, name = split_model_name(current)
        except ValueError:
            return None, None
        if base != self.base or not name or name in (self.config.name, f"{self.config.name}-r1"):
            return None, None
        folder = self.repo_models / name
        if not (folder / "adapter.gguf").is_file() or trained_layout(name) != self.operator_options:
            return None, None
        return current, folder

    # --- paths -----------------------------------------------------------------------
    @property
    def models(self) -> Path:
        """Models trained by this run (and a link to the start model), as a models folder."""
        return self.work / "models"

    def model_string(self, name: str) -> str:
        return f"local/{self.base}+{name}"

    # --- the run ---------------------------------------------------------------------
    def run(self) -> dict:
        self.models.mkdir(parents=True, exist_ok=True)
        for folder in (self.start_dir, self.incumbent_dir):
            if folder is not None:
                link = self.models / folder.name
                if not link.exists():
                    link.symlink_to(folder.resolve(), target_is_directory=True)
        held = self.state.done.get("heldout")
        if held is not None and held.get("scenarios") != self.config.test_scenarios:
            # another --test-scenarios on a run that goes on: that set is drawn again, and the
            # evaluation and the install decision made on it are made again
            for stage in ("heldout", "evaluate", "install"):
                self.state.done.pop(stage, None)
        previous = os.environ.get("SHOPFLOOR_MODELS_DIR")
        os.environ["SHOPFLOOR_MODELS_DIR"] = str(self.models.resolve())
        try:
            for i, stage in enumerate(STAGES, 1):
                if stage in self.state.done:
                    self.log(
                        f"[adapt {i}/{len(STAGES)}] {stage}: done before ({self.state.done[stage].get('summary', '')})"
                    )
                    continue
                self.log(f"[adapt {i}/{len(STAGES)}] {stage}: {self.describe(stage)}")
                t = time.monotonic()
                result = getattr(self, f"stage_{stage}")()
                result["seconds"] = round(time.monotonic() - t, 1)
                self.state.done[stage] = result
                self.state.save(self.work)
                left = self.estimate_left()
                self.log(
                    f"[adapt {i}/{len(STAGES)}] {stage}: {result.get('summary', 'done')} in {_fmt(result['seconds'])}"
                    + (f"; about {_fmt(left)} left" if left else "")
                )
        finally:
            if previous is None:
                os.environ.pop("SHOPFLOOR_MODELS_DIR", None)
            else:
                os.environ["SHOPFLOOR_MODELS_DIR"] = previous
        report = {
            "plant": self.loaded.plant.name,
            "start": self.config.start,
            "model": self.model_string(self.config.name),
            "stages": self.state.done,
            "wall_s_this_run": round(time.monotonic() - self.t0, 1),
        }
        (self.work / "report.json").write_text(json.dumps(report, indent=2, default=str) + "\n", encoding="utf-8")
        return report

    def describe(self, stage: str) -> str:
        c = self.config
        return {
            "spec": "the generator spec" + (f" {c.spec}" if c.spec else ""),
            "data": f"{c.scenarios} scenarios labelled by the SOP teacher on the twin",
            "heldout": f"{c.test_scenarios} fresh scenarios for the evaluation, never trained on",
            "train": f"LoRA from {c.start}, {c.epochs} epoch(s), device {c.device}",
            "check": f"the first round's model on the validation suites (kept as it is at {c.target:.0%} or more)",
            "onpolicy": f"{c.onpolicy_scenarios} scenarios with the trained model acting",
            "retrain": "training on the learner's mistakes with replay",
            "evaluate": "the held-out cases: SOP program, start model, "
            + (f"the plant's current model {self.incumbent}, " if self.incumbent else "")
            + "new model",
            "install": "install the new model if it beats the start model"
            + (" and the plant's current model" if self.incumbent else ""),
        }[stage] + f" (estimated {_fmt(self.estimate(stage))})"

    def estimate(self, stage: str) -> float:
        c, r = self.config, self.state.rate
        train_cases = self.state.done.get("data", {}).get("train_cases", c.scenarios * 4)
        if c.train_limit:
            train_cases = min(train_cases, c.train_limit)
        if stage == "spec":
            return 1.0
        if stage == "data":
            return c.scenarios * r("scenario_s")
        if stage == "heldout":
            return c.test_scenarios * r("scenario_s")
        if stage == "train":
            return r("load_s") + c.epochs * train_cases * self.example_s()
        if stage == "check":
            n = self.state.done.get("data", {}).get("validation_cases", c.scenarios // 10 * 4)
            return (n * r("eval_case_s") + r("load_s") / 4) if c.onpolicy else 0.0
        if stage == "onpolicy":
            return c.onpolicy_scenarios * r("learner_scenario_s") if self._onpolicy_wanted() else 0.0
        if stage == "retrain":
            return self._if_run("retrain") if self._retrain_needed() else 0.0
        if stage == "evaluate":
            sets = [
                self.state.done.get("data", {}).get("test_cases", c.scenarios // 10 * 4),
                self.state.done.get("heldout", {}).get("cases", c.test_scenarios * 3),
            ]
            n = sum(min(k, c.eval_limit) if c.eval_limit else k for k in sets)
            k = 3 if self.incumbent else 2  # the start, the plant's current model, the new one
            return k * n * r("eval_case_s") + k * r("load_s") / 4
        return 1.0

    def estimate_left(self) -> float:
        return sum(self.estimate(s) for s in STAGES if s not in self.state.done)

    def spent(self) -> float:
        """Seconds the stages done so far took (over every run that went on in this folder)."""
        return sum(float(d.get("seconds") or 0.0) for d in self.state.done.values())

    def _onpolicy_wanted(self) -> bool:
        return self._skip_onpolicy() is None

    def _skip_onpolicy(self) -> str | None:
        """Why the on-policy round (and so the retraining) does not run, or None when it does."""
        c = self.config
        if not c.onpolicy:
            return "skipped (--no-onpolicy)"
        kept = self._first_round_kept()
        if kept is not None:
            return f"skipped: {kept}"
        if c.budget_min is not None and "onpolicy" not in self.state.done:
            # on-policy, retraining (as if needed) and evaluation against the minutes left
            need = sum(self._if_run(s) for s in ("onpolicy", "retrain", "evaluate", "install"))
            # before the first round is done, its estimate counts as spent: the time left is known early
            ahead = sum(
                self.estimate(s) for s in ("spec", "data", "heldout", "train", "check") if s not in self.state.done
            )
            left = c.budget_min * 60 - self.spent() - ahead
            if need > left:
                return (
                    f"skipped for the budget: the on-policy round, the retraining and the evaluation would take "
                    f"about {_fmt(need)}, {_fmt(max(0.0, left))} of --budget {c.budget_min:g} min is left"
                )
        return None

    def _first_round_kept(self) -> str | None:
        """Why the check kept the first round's model as it is, or None when it did not."""
        check = self.state.done.get("check") or {}
        score = check.get("lenient")
        if score is not None and check.get("cases") and score >= self.config.target:
            return (
                f"the first round's model scored {score:.1%} on {check['cases']} validation cases "
                f"(target {self.config.target:.0%})"
            )
        return None

    def _if_run(self, stage: str) -> float:
        """A stage's estimate if the on-policy round runs and finds mistakes to retrain on."""
        c, r = self.config, self.state.rate
        if stage == "onpolicy":
            return c.onpolicy_scenarios * r("learner_scenario_s")
        if stage == "retrain":
            n = c.replay + 40
            if c.train_limit:
                n = min(n, c.train_limit)
            return r("load_s") + c.epochs * n * self.example_s()
        if stage == "evaluate":
            return self.estimate("evaluate") * 1.5  # a third model: both rounds are scored
        return self.estimate(stage)

    # --- stages ------------------------------------------------------------------------
    def stage_spec(self) -> dict:
        from shopfloor.dataset.generate import load_spec

        out = self.work / "generator.yaml"
        source = self.config.spec or default_spec_path(self.config.plant)
        if source is not None:
            load_spec(Path(source))  # a broken spec fails here, with its file and line
            shutil.copyfile(source, out)
            how = f"copied from {source}"
        else:
            try:
                from shopfloor.dataset.derive import derive_spec, spec_to_yaml
            except ImportError as exc:  # pragma: no cover - the derive module ships with this one
                raise AdaptError(f"no generator spec for {self.config.plant} and none can be derived: {exc}") from None
            out.write_text(spec_to_yaml(derive_spec(self.loaded)), encoding="utf-8")
            load_spec(out)
            how = "derived from the plant"
        return {"spec": str(out), "summary": f"spec {how}"}

    def stage_data(self) -> dict:
        from shopfloor.dataset.generate import generate, load_spec
        from shopfloor.dataset.model import split_of
        from shopfloor.progress import Progress

        c = self.config
        spec = load_spec(self.work / "generator.yaml")
        out = self.work / "data"
        bar = Progress("adapt: data", c.scenarios, unit=" scenarios")
        t = time.monotonic()

        def progress(i, n, name, state, kept):
            bar.update(i, f"{name}: {state}, {kept} cases")

        # Suites go to train / validation / test by a hash of their name, so a few dozen scenarios
        # can leave the test split nearly empty: draw more (the first draws stay the same) until
        # it holds MIN_TEST_SHARE of the cases and at least MIN_TEST_CASES, up to 4x the scenarios.
        # Runs are kept between rounds: each round runs only its new scenarios.
        n = c.scenarios
        runs: dict = {}
        while True:
            shutil.rmtree(out, ignore_errors=True)
            manifest, stats = generate(
                self.loaded,
                spec,
                out,
                n,
                seed=c.seed,
                progress=progress,
                min_sop=MIN_SOP_PER_SCENARIO * n,
                runs=runs,
                by_branch=True,  # a step's branches in equal shares: the choice, not the commoner branch
            )
            split = {"train": 0, "validation": 0, "test": 0}
            for name, k in manifest.suites.items():
                split[split_of(name)] += k
            total = sum(split.values())
            enough = split["test"] >= max(MIN_TEST_CASES, MIN_TEST_SHARE * total) and split["train"] > 0
            if enough or n >= 4 * c.scenarios:
                break
            n = min(4 * c.scenarios, n + max(1, c.scenarios // 2))
            bar.close()
            self.log(f"  {split['test']} test cases of {total}: drawing {n} scenarios")
            bar = Progress("adapt: data", n, unit=" scenarios")
        bar.close()
        self.state.rates["scenario_s"] = (time.monotonic() - t) / max(1, n)
        if split["test"] == 0 or split["train"] == 0:
            raise AdaptError(
                f"{n} scenarios gave no {'test' if split['test'] == 0 else 'train'} suites "
                f"(split {split}); use more --scenarios"
            )
        return {
            "dataset": str(out),
            "cases": manifest.counts["total"]["cases"],
            "types": manifest.counts["type"],
            "train_cases": split["train"],
            "validation_cases": split["validation"],
            "test_cases": split["test"],
            "scenarios": n,
            "failed_scenarios": stats.failures[:10],
            "summary": f"{manifest.counts['total']['cases']} cases ({split['train']} train, {split['test']} test)",
        }

    def stage_heldout(self) -> dict:
        from shopfloor.dataset.generate import generate, load_spec
        from shopfloor.progress import Progress

        c = self.config
        out = self.work / "heldout"
        shutil.rmtree(out, ignore_errors=True)
        if c.test_scenarios <= 0:
            return {"cases": 0, "scenarios": 0, "summary": "none (--test-scenarios 0): the test split alone"}
        spec = load_spec(self.work / "generator.yaml")
        bar = Progress("adapt: held-out", c.test_scenarios, unit=" scenarios")

        def progress(i, n, name, state, kept):
            bar.update(i, f"{name}: {state}, {kept} cases")

        # Another seed than the data (c.seed) and the on-policy round (c.seed + 100_000); the
        # first draws cover every fault kind, and the cases are balanced by the spec's
        # unexpected ratio alone (no min_sop): faults as often as `shopfloor dataset generate`
        # gives them, which a plant's own check would run.
        manifest, stats = generate(
            self.loaded, spec, out, c.test_scenarios, seed=c.seed + HELDOUT_SEED, progress=progress, by_branch=True
        )
        bar.close()
        types = manifest.counts["type"]
        total = manifest.counts["total"]["cases"]
        return {
            "dataset": str(out),
            "cases": total,
            "types": types,
            "scenarios": c.test_scenarios,
            "seed": c.seed + HELDOUT_SEED,
            "failed_scenarios": stats.failures[:10],
            "summary": f"{total} cases ({types.get('sop', 0)} SOP steps, {types.get('unexpected', 0)} unexpected) "
            f"from {c.test_scenarios} scenarios",
        }

    def _finetune(self, datasets: list[str], init: Path | None, name: str) -> dict:
        from shopfloor.finetune.main import finetune_main

        c = self.config
        t = time.monotonic()
        card = finetune_main(
            datasets,
            Path(c.plant),
            base=self.base,
            method="lora",
            epochs=c.epochs,
            out=self.models / name,
            device=c.device,
            seed=c.seed,
            lr=c.lr,
            max_tokens=c.max_tokens,
            limit=c.train_limit,
            grad_accum=4,
            init_adapter=init,
            validation_limit=16,
            operator_options=self.operator_options or None,
            log=lambda m: self.log(f"  {m}"),
        )
        n = card["data"]["train"]["examples"] * c.epochs
        train_s = card["wall_seconds"]["train"]
        if n:
            self.state.rates["train_example_s"] = train_s / n
            tokens = self.prompt_tokens()
            if tokens:
                self.state.rates["train_token_s"] = train_s / n / tokens
        self.state.rates["load_s"] = max(0.0, time.monotonic() - t - train_s)
        return card

    def train_selection(self) -> tuple[Path, dict]:
        """The first round's train cases: all of the data's, or with ``--train-limit`` a seeded
        sample of that many drawn from every scenario, faults at the spec's unexpected ratio and
        "nothing to do" points at :data:`IDLE_SHARE` (as many as there are, up to it).

        ``finetune --limit`` keeps the first cases in suite order, i.e. only the first scenarios
        drawn (150 of the bottling line's 60 scenarios' cases came from its first ones), and the
        data stage's floor of SOP steps per scenario leaves faults rarer than the spec asks: the
        bottling line's adapter then answered ``stand_by()`` to 4 of 11 fresh faults its start
        had alerted to. The sample is written as ``<work>/train`` with the validation suites
        (suites keep their names, so their split); the test suites stay out."""
        import random

        from shopfloor.dataset.generate import load_spec
        from shopfloor.dataset.model import read_dataset, split_of, write_dataset

        c = self.config
        data = self.work / "data"
        if not c.train_limit:
            return data, {}
        manifest, suites = read_dataset(data)
        if manifest is None:
            raise AdaptError(f"{data}: no manifest.json (the data stage writes one): run with --restart")
        train = _split_cases(suites, "train")
        if len(train) <= c.train_limit:
            return data, {}
        ratio = load_spec(self.work / "generator.yaml").unexpected_ratio
        rng = random.Random(c.seed)
        unexpected = [x for x in train if x.type == "unexpected"]
        idle = [x for x in train if x.type != "unexpected" and x.tags.get("idle") == "true"]
        sop = [x for x in train if x.type != "unexpected" and x.tags.get("idle") != "true"]
        k = min(len(unexpected), round(c.train_limit * ratio))
        j = min(len(idle), round(c.train_limit * IDLE_SHARE))
        rest = c.train_limit - k - j
        if rest > len(sop):  # too few SOP steps: the idle points fill up
            j = min(len(idle), j + rest - len(sop))
        chosen = rng.sample(unexpected, k) + rng.sample(idle, j)
        chosen += rng.sample(sop, min(len(sop), c.train_limit - len(chosen)))
        ids = {x.id for x in chosen}
        kept = {
            name: ([x for x in cs if x.id in ids] if split_of(name) == "train" else cs)
            for name, cs in suites.items()
            if split_of(name) != "test"  # validation suites whole: training validates on them
        }
        out = self.work / "train"
        shutil.rmtree(out, ignore_errors=True)
        write_dataset(out, {n: cs for n, cs in kept.items() if cs}, manifest)
        return out, {
            "train_sample": len(chosen),
            "of": len(train),
            "unexpected": k,
            "idle": j,
            "scenarios": sum(1 for name, cs in kept.items() if cs and split_of(name) == "train"),
        }

    def stage_train(self) -> dict:
        name = f"{self.config.name}-r1"
        dataset, sample = self.train_selection()
        card = self._finetune([str(dataset)], self.start_dir, name)
        v = card.get("validation", {}).get("command") or {}
        return {
            "model": self.model_string(name),
            "examples": card["data"]["train"]["examples"],
            "validation_lenient": v.get("lenient"),
            **({"sample": sample} if sample else {}),
            "summary": f"{self.model_string(name)} trained on {card['data']['train']['examples']} examples"
            + (
                f" (a sample of {sample['of']} from {sample['scenarios']} scenarios, {sample['unexpected']} unexpected, "
                f"{sample.get('idle', 0)} with nothing to do)"
                if sample
                else ""
            ),
        }

    def stage_check(self) -> dict:
        from shopfloor.dataset.evaluate import evaluate, model_answerer
        from shopfloor.llm.backends import backend_for
        from shopfloor.llm.local import local_model
        from shopfloor.progress import Progress

        c = self.config
        if not c.onpolicy:
            return {"skipped": True, "summary": "nothing to decide (--no-onpolicy)"}
        cases = _split_cases(_suites(self.work / "data"), "validation")
        if not cases:
            return {"cases": 0, "summary": "no validation suites: the on-policy round decides"}
        m = self.state.done["train"]["model"]
        bar = Progress("adapt: check", len(cases))
        t = time.monotonic()
        report = evaluate(
            self.loaded, cases, model_answerer(self.loaded, backend_for(m), m, grammar=True), m, "", progress=bar
        )
        bar.close()
        local_model(m.split("/", 1)[1]).unload()
        self.state.rates["eval_case_s"] = (time.monotonic() - t) / len(cases)
        score = _score(report)
        kept = score["lenient"] >= c.target
        return {
            "model": m,
            "cases": len(cases),
            "lenient": score["lenient"],
            "strict": score["strict"],
            "kept": kept,
            "summary": f"{score['lenient']:.1%} lenient on {len(cases)} validation cases: "
            + ("kept as it is" if kept else f"under the target {c.target:.0%}, the on-policy round runs"),
        }

    def stage_onpolicy(self) -> dict:
        from shopfloor.dataset.generate import generate, load_spec
        from shopfloor.progress import Progress

        c = self.config
        skip = self._skip_onpolicy()
        if skip is not None:
            return {"skipped": True, "summary": skip}
        spec = load_spec(self.work / "generator.yaml")
        out = self.work / "onpolicy"
        learner = self.state.done["train"]["model"]
        bar = Progress("adapt: on-policy", c.onpolicy_scenarios, unit=" scenarios")
        t = time.monotonic()

        def progress(i, n, name, state, kept):
            bar.update(i, f"{name}: {state}, {kept} cases")

        manifest, _ = generate(
            self.loaded,
            spec,
            out,
            c.onpolicy_scenarios,
            seed=c.seed + 100_000,
            progress=progress,
            learner=learner,
            intervene=True,
            every_fault=False,
        )
        bar.close()
        self.state.rates["learner_scenario_s"] = (time.monotonic() - t) / max(1, c.onpolicy_scenarios)
        wrong = sum(1 for cases in _suites(out).values() for case in cases if case.tags.get("learner") == "wrong")
        total = manifest.counts["total"]["cases"]
        return {
            "dataset": str(out),
            "cases": total,
            "learner_wrong": wrong,
            "summary": f"the learner was wrong at {wrong} of {total} decision points",
        }

    def _onpolicy_score(self) -> tuple[int, float]:
        """The on-policy round's mistakes and the share of its decision points the learner got right."""
        onp = self.state.done.get("onpolicy", {})
        wrong, total = onp.get("learner_wrong") or 0, onp.get("cases") or 0
        return wrong, (1.0 - wrong / total if total else 1.0)

    def _retrain_needed(self) -> bool:
        return self._skip_retrain() is None

    def _skip_retrain(self) -> str | None:
        """Why the retraining does not run, or None when it does."""
        c = self.config
        onp = self.state.done.get("onpolicy")
        if onp is None:
            return self._skip_onpolicy()  # not known yet: as if the round will find mistakes
        if onp.get("skipped"):
            return "no on-policy round"
        skip = self._first_round_kept()  # a run that goes on after its check passed
        if skip is not None:
            return skip
        wrong, right = self._onpolicy_score()
        if not wrong:
            return "nothing to retrain on"
        if right >= c.retrain_below:
            return (
                f"the learner was right at {right:.1%} of the points it reached (retrain below {c.retrain_below:.0%})"
            )
        if c.budget_min is not None and "retrain" not in self.state.done:
            need = self._if_run("retrain") + self._if_run("evaluate")
            left = c.budget_min * 60 - self.spent()
            if need > left:
                return (
                    f"skipped for the budget: the retraining and the evaluation would take about {_fmt(need)}, "
                    f"{_fmt(max(0.0, left))} of --budget {c.budget_min:g} min is left"
                )
        return None

    def stage_retrain(self) -> dict:
        c = self.config
        r1 = f"{c.name}-r1"
        why = self._skip_retrain()
        if why is not None:
            shutil.rmtree(self.models / c.name, ignore_errors=True)
            shutil.copytree(self.models / r1, self.models / c.name, ignore=shutil.ignore_patterns("peft"))
            _rename_card(self.models / c.name, c.name, self.base)
            return {"model": self.model_string(c.name), "summary": f"{why}: the first round's model"}
        datasets = [str(self.work / "onpolicy"), f"{self.work / 'data'}:{c.replay}"]
        card = self._finetune(datasets, self.models / r1, c.name)
        return {
            "model": self.model_string(c.name),
            "examples": card["data"]["train"]["examples"],
            "summary": f"{self.model_string(c.name)} trained on {card['data']['train']['examples']} examples",
        }

    def stage_evaluate(self) -> dict:
        from shopfloor.dataset.evaluate import evaluate, model_answerer, sop_program_answerer
        from shopfloor.finetune.card import add_evaluation
        from shopfloor.llm.backends import backend_for
        from shopfloor.llm.local import local_model
        from shopfloor.progress import Progress

        c = self.config
        split_cases = _split_cases(_suites(self.work / "data"), "test")
        fresh = self.work / "heldout"
        fresh_cases = (
            [case for _, cs in sorted(_suites(fresh).items()) for case in cs]
            if (fresh / "manifest.json").is_file()
            else []
        )
        if c.eval_limit:
            split_cases, fresh_cases = split_cases[: c.eval_limit], fresh_cases[: c.eval_limit]
        # Every model answers both sets in one pass (cases of a module share their prompt's
        # prefix); each set is reported on its own and the two together decide.
        cases = split_cases + fresh_cases
        selections: list[tuple[dict, int, int]] = [
            ({"dataset": str(self.work / "data"), "split": "test", "tags": {}, "grammar": True}, 0, len(split_cases)),
            ({"dataset": str(fresh), "split": None, "tags": {}, "grammar": True}, len(split_cases), len(cases)),
        ]
        t = time.monotonic()
        reports = []
        r1 = f"{c.name}-r1"
        # The on-policy round can cost more than it gains (it did on the sorter: 96.5 % after the
        # first round, 87.7 % after it): both rounds' models are scored, the better one kept.
        retrained = bool(self.state.done.get("retrain", {}).get("examples"))
        models = (
            ["sop-program", c.start]
            + ([self.incumbent] if self.incumbent else [])
            + ([self.model_string(r1)] if retrained else [])
            + [self.model_string(c.name)]
        )
        n_llm = 0
        for m in models:
            bar = Progress(f"adapt: eval {m}", len(cases))
            if m == "sop-program":
                answerer = sop_program_answerer(self.loaded)
            else:
                answerer = model_answerer(self.loaded, backend_for(m), m, grammar=True)
                n_llm += len(cases)
            reports.append(evaluate(self.loaded, cases, answerer, m, str(self.work / "data"), progress=bar))
            bar.close()
            if m.startswith("local/"):
                local_model(m.split("/", 1)[1]).unload()  # one embedded model in memory at a time
        if n_llm:
            self.state.rates["eval_case_s"] = (time.monotonic() - t) / n_llm
        for r in reports:
            r["sets"] = {
                ("test split" if sel["split"] else "fresh scenarios"): _score(_part(r, sel, a, b))
                for sel, a, b in selections
                if b > a
            }
        (self.work / "eval.json").write_text(json.dumps(reports, indent=2, ensure_ascii=False) + "\n")
        rows = {r["model"]: _score(r) | {"sets": r["sets"]} for r in reports}
        final = self.model_string(c.name)
        chosen = "on-policy round" if retrained else "first round"
        if retrained:
            first, second = rows[self.model_string(r1)], rows[final]
            if (first["lenient"], first["strict"]) > (second["lenient"], second["strict"]):
                chosen = "first round"
                # the on-policy round's model stays as <name>-r2; <name> becomes the first round's
                r2 = self.models / f"{c.name}-r2"
                shutil.rmtree(r2, ignore_errors=True)
                (self.models / c.name).rename(r2)
                _rename_card(r2, r2.name, self.base)
                shutil.copytree(self.models / r1, self.models / c.name, ignore=shutil.ignore_patterns("peft"))
                _rename_card(self.models / c.name, c.name, self.base)
                reports = [
                    r if r["model"] != self.model_string(r1) else dict(r, model=final)
                    for r in reports
                    if r["model"] != final
                ]
                rows = {
                    **{k: v for k, v in rows.items() if k not in (final, self.model_string(r1))},
                    self.model_string(r1): first,
                    self.model_string(f"{c.name}-r2"): second,
                    final: first,
                }
        for sel, a, b in selections:
            if b > a:
                add_evaluation(
                    self.models / c.name,
                    [
                        _part(r, sel, a, b)
                        for r in reports
                        if r["model"] in ("sop-program", c.start, final) or r["model"] == self.incumbent
                    ],
                    sel,
                )
        return {
            "cases": len(cases),
            "test_split_cases": len(split_cases),
            "fresh_cases": len(fresh_cases),
            "scores": rows,
            "kept": chosen,
            "incumbent": self.incumbent,
            "summary": ", ".join(
                f"{m} {s['lenient']:.1%} lenient"
                + (f" (worst branch {s['worst_branch']:.0%})" if s.get("worst_branch") is not None else "")
                for m, s in rows.items()
                if m != final
            )
            + f"; {c.name} is the {chosen}'s model",
        }

    def stage_install(self) -> dict:
        c = self.config
        scores = self.state.done["evaluate"]["scores"]
        new = scores[self.model_string(c.name)]

        def beats(old: dict) -> bool:
            return (new["lenient"], new["strict"]) > (old["lenient"], old["strict"])

        if not c.install:
            return {"installed": False, "summary": "not installed (--no-install)"}
        rivals = [("the start model", c.start)]
        incumbent = self.state.done.get("evaluate", {}).get("incumbent")
        if incumbent and incumbent in scores:
            rivals.append((f"the plant's current model {incumbent}", incumbent))
        for what, m in rivals:
            if not beats(scores[m]):
                return {
                    "installed": False,
                    "summary": f"not installed: {new['lenient']:.1%} lenient does not beat {what}'s "
                    f"{scores[m]['lenient']:.1%}",
                }
        target = self.repo_models / c.name
        shutil.rmtree(target, ignore_errors=True)
        shutil.copytree(self.models / c.name, target, ignore=shutil.ignore_patterns("peft"))
        original = Path(c.plant).read_text(encoding="utf-8")
        layout = set_operator_options_in_file(Path(c.plant), self.operator_options)
        try:
            before = set_default_model(Path(c.plant), self.model_string(c.name))
        except AdaptError:
            Path(c.plant).write_text(original, encoding="utf-8")  # the layout without its model: neither
            raise
        options = ", ".join(f"{k}: {v}" for k, v in self.operator_options.items())
        return {
            "installed": True,
            "model_dir": str(target),
            "previous_default": before,
            "operator_options": self.operator_options,
            "previous_operator_options": layout,
            "summary": f"installed {target}; {c.plant} models: default: {self.model_string(c.name)} (was {before or '-'})"
            + (f"; its operators set {options}" if options else ""),
        }


def _part(report: dict, selection: dict, a: int, b: int) -> dict:
    """The report of the held-out cases ``a:b`` of ``report`` (one of the sets answered together)."""
    from shopfloor.dataset import metrics

    rows = report["cases"][a:b]
    return {"model": report["model"], "dataset": selection["dataset"], **metrics.summarize(rows), "cases": rows}


def _score(report: dict) -> dict:
    total = report.get("overall") or {}
    branches = branch_recall(report.get("cases") or [])
    return {
        "strict": total.get("strict") or 0.0,
        "lenient": total.get("lenient") or 0.0,
        "n": total.get("n", 0),
        "sop_lenient": (report.get("sop") or {}).get("lenient"),
        "unexpected_lenient": (report.get("unexpected") or {}).get("lenient"),
        **({"branches": branches, "worst_branch": min(b["recall"] for b in branches.values())} if branches else {}),
    }


def branch_recall(cases: list[dict]) -> dict[str, dict]:
    """For each step that chooses between branches (one function, several text arguments among the
    expected calls: ``set_diverter('divert')`` / ``set_diverter('continue')``), each branch's
    right answers: a model that always takes the commoner branch scores well overall and 0 here."""
    from shopfloor.dataset.generate import branch_of

    by_fn: dict[str, dict[str, list[bool]]] = {}
    for c in cases:
        if c.get("type") == "sop" and c.get("expected"):
            br = branch_of(c["expected"])
            by_fn.setdefault(br.split("(", 1)[0], {}).setdefault(br, []).append(bool(c.get("lenient")))
    out = {}
    for brs in by_fn.values():
        if len(brs) > 1:
            for br, ok in sorted(brs.items()):
                out[br] = {"n": len(ok), "right": sum(ok), "recall": round(sum(ok) / len(ok), 4)}
    return out


def _split_cases(suites: dict, split: str) -> list:
    """The cases of the suites of one split (train / validation / test), in suite order."""
    from shopfloor.dataset.model import split_of

    return [case for name, cs in sorted(suites.items()) if split_of(name) == split for case in cs]


def _suites(dataset: Path) -> dict:
    from shopfloor.dataset.model import read_dataset

    return read_dataset(dataset)[1]


def _rename_card(folder: Path, name: str, base: str) -> None:
    path = folder / "card.json"
    if path.is_file():
        card = json.loads(path.read_text(encoding="utf-8"))
        card["name"] = name
        card["model_string"] = f"local/{base}+{name}"
        path.write_text(json.dumps(card, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
