"""Call grammars: every plant module's grammar allows exactly the valid canonical calls."""

from __future__ import annotations

import json
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shopfloor.calls import CallError, parse_and_bind
from shopfloor.llm.grammar import (
    REASON_MAX,
    Grammar,
    GrammarError,
    GrammarOptions,
    call_grammar,
    function_name_grammar,
    int_range,
    number_range,
    observed_numbers,
    observed_strings,
)
from shopfloor.plant.loader import load_plant

from .conftest import PLANTS


def _modules() -> list:
    out = []
    for path in PLANTS:
        lp = load_plant(path)
        for mid, module in lp.plant.modules.items():
            out.append(pytest.param(module, id=f"{path.stem}.{mid}"))
    return out


MODULES = _modules()


def _answer(command: str, reason: str = "because") -> str:
    return '{"reason":' + json.dumps(reason) + ', "command":' + json.dumps(command, ensure_ascii=False) + "}"


def _examples(module):
    """Canonical calls of every function: its declared examples, else a call built from its schema."""
    out = []
    for fn in module.functions:
        if fn.examples:
            out += [parse_and_bind(e, module.function_map).canonical() for e in fn.examples]
        else:
            args = []
            for p in fn.params:
                v = (
                    p.enum[0]
                    if p.enum
                    else (
                        p.typical[0]
                        if p.typical
                        else {"string": "x", "bool": True}.get(p.type, p.min if p.min is not None else 1)
                    )
                )
                args.append(f"{p.name}={v!r}" if fn.call_style == "keyword" else repr(v))
            out.append(parse_and_bind(f"{fn.name}({', '.join(args)})", module.function_map).canonical())
    return out


@pytest.mark.parametrize("module", MODULES)
def test_random_members_of_the_grammar_are_valid_calls(module):
    grammar = call_grammar(module.functions)
    rng = random.Random(7)
    seen = set()
    for _ in range(400):
        text = grammar.sample(rng)
        assert grammar.matches(text), text
        answer = json.loads(text)
        assert set(answer) == {"reason", "command"}
        assert 1 <= len(answer["reason"]) <= REASON_MAX
        call = parse_and_bind(answer["command"], module.function_map)  # raises if invalid
        seen.add(call.name)
    assert len(seen) >= min(len(module.functions), 5)


@pytest.mark.parametrize("module", MODULES)
def test_canonical_examples_are_accepted(module):
    grammar = call_grammar(module.functions)
    for call in _examples(module):
        assert grammar.matches(_answer(call)), f"the grammar of {module.name} rejects {call}"


@pytest.mark.parametrize("module", MODULES)
def test_every_option_set_keeps_answers_valid(module):
    text = "task: move it for 7 seconds, spindle_rpm: 1500, shelf 'A_12' and 'red cube'. [12:00:03]"
    for options in [
        GrammarOptions(numbers="typical"),
        GrammarOptions(numbers="observed", observed=text),
        GrammarOptions(strings="observed", observed=text),
        GrammarOptions(reason_max=5, string_max=3),
    ]:
        grammar = call_grammar(module.functions, options)
        rng = random.Random(3)
        for _ in range(150):
            answer = json.loads(grammar.sample(rng))
            assert len(answer["reason"]) <= options.reason_max
            parse_and_bind(answer["command"], module.function_map)


def test_lab_grammar_rejects_invalid_calls(lab):
    m = lab.plant.modules["storage_station"]
    g = call_grammar(m.functions)
    assert g.matches(_answer("conveyor_1_run('forward', 13)"))
    assert g.matches(_answer("conveyor_1_run('reverse', 0.5)"))
    assert g.matches(_answer("robot_arm_pick('A_13')"))
    assert g.matches(_answer("query_inventory_workpiece_position('white plastic cylinder')"))
    for bad in [
        "conveyor_9_run('forward', 13)",  # unknown function
        "conveyor_1_run('sideways', 13)",  # not an enum value
        "conveyor_1_run('forward', 61)",  # above max
        "conveyor_1_run('forward', 0.4)",  # below min
        "conveyor_1_run('forward')",  # missing argument
        "conveyor_1_run(direction='forward', time=13)",  # positional function
        'conveyor_1_run("forward", 13)',  # not the canonical quotes
        "robot_arm_pick('Z_99')",  # not a shelf
        "query_inventory_workpiece_position('it''s')",  # quote inside a string
        "query_inventory_workpiece_position('')",  # empty string
        "alert_to_supervisor('" + "x" * 61 + "')",  # too long
        "robot_arm_reset(1)",  # no parameters
        "robot_arm_reset()  ",
    ]:  # trailing junk
        assert not g.matches(_answer(bad)), bad
    assert not g.matches(_answer("robot_arm_reset()", reason=""))
    assert g.matches(_answer("robot_arm_reset()", reason="x" * REASON_MAX))
    assert not g.matches(_answer("robot_arm_reset()", reason="x" * (REASON_MAX + 1)))
    assert not g.matches(_answer("robot_arm_reset()", reason="two\nlines"))
    assert not g.matches('{"command":"robot_arm_reset()", "reason":"r"}')


def test_keyword_functions_use_keywords(lab):
    m = lab.plant.modules["painting_station"]
    g = call_grammar(m.functions)
    assert g.matches(_answer("run_painting(color='red', mode='triangle')"))
    assert not g.matches(_answer("run_painting('red', 'triangle')"))
    assert not g.matches(_answer("run_painting(mode='triangle', color='red')"))
    cnc = lab.plant.modules["cnc_station"]
    g = call_grammar(cnc.functions)
    assert g.matches(_answer("run_CNC(tool='mill', spindle_rpm=2500, cutting_depth=1.5, cutting_length=12)"))
    assert not g.matches(_answer("run_CNC(tool='mill', spindle_rpm=2500.5, cutting_depth=1.5, cutting_length=12)"))
    assert not g.matches(_answer("run_CNC(tool='mill', spindle_rpm=99, cutting_depth=1.5, cutting_length=12)"))


def test_number_policies(lab):
    fn = lab.plant.modules["storage_station"].function_map["conveyor_1_run"]
    typical = call_grammar([fn], GrammarOptions(numbers="typical"))
    assert typical.matches(_answer("conveyor_1_run('forward', 8)"))
    assert not typical.matches(_answer("conveyor_1_run('forward', 7)"))
    observed = call_grammar([fn], GrammarOptions(numbers="observed", observed="[C1][12:00:07] run it for 7 s"))
    assert observed.matches(_answer("conveyor_1_run('forward', 7)"))
    assert observed.matches(_answer("conveyor_1_run('forward', 13)"))  # typical values stay
    assert not observed.matches(_answer("conveyor_1_run('forward', 12)"))  # clock digits do not count


def test_observed_values_ignore_identifiers_and_clock_times():
    text = "[Cell][System][12:04:23] PE3 sees parcel A_13 at 2.5 m; spindle_rpm: 1500 and 'red cube' at 'A_13'."
    assert observed_numbers(text) == [2.5, 1500.0]
    assert observed_strings(text) == ["red cube", "A_13"]


def test_function_subset_and_command_start(lab):
    m = lab.plant.modules["robot"]
    g = call_grammar(m.functions, GrammarOptions(functions=("load", "unload")))
    assert g.matches(_answer("load()")) and not g.matches(_answer("navigate_to('user')"))
    tail = call_grammar(m.functions, GrammarOptions(start="command"))
    assert tail.matches("navigate_to('user')\"}") and not tail.matches(_answer("load()"))
    with pytest.raises(GrammarError, match="unknown function"):
        call_grammar(m.functions, GrammarOptions(functions=("fly",)))
    first = function_name_grammar(m.functions)
    assert first.matches('{"reason":"r", "command":"navigate_to(')


@settings(max_examples=150, deadline=None)
@given(st.integers(-2000, 2000), st.integers(0, 3000))
def test_int_range_is_exact(lo, width):
    hi = lo + width
    g = Grammar({"root": int_range(lo, hi)})
    for v in {lo - 1, lo, lo + 1, (lo + hi) // 2, hi - 1, hi, hi + 1, -hi, 0, 10 * abs(hi) + 7}:
        assert g.matches(str(v)) == (lo <= v <= hi), (lo, hi, v)
    if hi > 0:
        assert not g.matches("0" + str(hi)), "no leading zeros"


@settings(max_examples=60, deadline=None)
@given(st.floats(-50, 50).map(lambda x: round(x, 1)), st.floats(0.5, 80).map(lambda x: round(x, 1)))
def test_number_range_never_leaves_the_range(lo, width):
    hi = round(lo + width, 1)
    try:
        g = Grammar({"root": number_range(lo, hi, integer=False)})
    except GrammarError:
        return
    rng = random.Random(1)
    for _ in range(200):
        v = float(g.sample(rng))
        assert lo <= v <= hi, (lo, hi, v)


def test_gbnf_text_is_well_formed(lab):
    gbnf = call_grammar(lab.plant.modules["storage_station"].functions).gbnf()
    assert gbnf.startswith('root ::= "{\\"reason\\":\\"" reason')
    names = [line.split(" ::= ")[0] for line in gbnf.splitlines()]
    assert len(names) == len(set(names))
    with pytest.raises(GrammarError, match="undefined rule"):
        from shopfloor.llm.grammar import Ref

        Grammar({"root": Ref("nowhere")})


def test_an_empty_function_list_is_an_error():
    with pytest.raises(GrammarError):
        call_grammar([])


def test_invalid_json_or_call_never_matches(lab):
    m = lab.plant.modules["storage_station"]
    g = call_grammar(m.functions)
    rng = random.Random(11)
    for _ in range(200):
        text = g.sample(rng)
        cut = rng.randrange(1, len(text))
        mutated = text[:cut] + rng.choice(["'", '"', "\\", ")", "(", ",", "x", ""]) + text[cut + 1 :]
        if g.matches(mutated):
            try:
                parse_and_bind(json.loads(mutated)["command"], m.function_map)
            except (CallError, ValueError) as exc:  # pragma: no cover - would be a grammar bug
                pytest.fail(f"grammar accepts an invalid answer {mutated!r}: {exc}")


def test_observed_strings_narrow_long_enums_only(lab):
    fns = lab.plant.modules["robot"].function_map
    text = "task: load the workpiece from CNC Station and transport it to user."
    g = call_grammar([fns["navigate_to"]], GrammarOptions(strings="observed", observed=text))
    assert g.matches(_answer("navigate_to('user')")) and g.matches(_answer("navigate_to('CNC Station')"))
    assert not g.matches(_answer("navigate_to('base')"))
    fn = lab.plant.modules["storage_station"].function_map["conveyor_1_run"]
    g = call_grammar([fn], GrammarOptions(strings="observed", observed="forward"))
    assert g.matches(_answer("conveyor_1_run('reverse', 2)"))  # short enums stay whole
