"""Reading answers: the reason and command, or an error that says what is wrong and where."""

from __future__ import annotations

import pytest

from shopfloor.llm.answer import AnswerError, parse_answer, parse_decision


@pytest.mark.parametrize(
    "text,reason,command",
    [
        (
            '{"reason": "carrier at BG56", "command": "conveyor_1_run(\'forward\', 13)"}',
            "carrier at BG56",
            "conveyor_1_run('forward', 13)",
        ),
        ('\n{"reason":"r", "command":"load()"}\nInput: more text', "r", "load()"),
        ('```json\n{"command": "load()", "reason": "x"}\n```', "x", "load()"),
        ('Sure! {"command": " load() "}', "", "load()"),
    ],
)
def test_answers_are_read(text, reason, command):
    a = parse_answer(text)
    assert (a.reason, a.command) == (reason, command)


@pytest.mark.parametrize(
    "text,code,words",
    [
        ("", "empty", "empty"),
        ("   \n", "empty", "empty"),
        ("I would run the conveyor.", "not_json", "no '{'"),
        ('{"reason": "x", "command": ', "not_json", "line 1 column 28"),
        ('{"reason": "x"\n "command": "load()"}', "not_json", "line 2 column 2"),
        ("{'reason': 'x', 'command': 'load()'}", "not_json", "property name enclosed in double quotes"),
        ('{"reason": "x"}', "missing_key", "no \"command\" key (keys: 'reason')"),
        ('{"reason": "x", "command": 3}', "wrong_type", "got int 3"),
        ('{"reason": 1, "command": "load()"}', "wrong_type", '"reason" must be a string'),
        ('{"reason": "x", "command": ""}', "empty", '"command" is empty'),
        ("x" * 9000, "too_long", "at most 8000"),
    ],
)
def test_malformed_answers_get_precise_errors(text, code, words):
    with pytest.raises(AnswerError) as info:
        parse_answer(text)
    assert info.value.code == code
    assert words in str(info.value)


def test_non_text_answer():
    with pytest.raises(AnswerError) as info:
        parse_answer(None)
    assert info.value.code == "wrong_type"


def test_decisions_are_bound_and_canonical(lab):
    functions = lab.plant.modules["storage_station"].function_map
    d = parse_decision('{"reason": "go", "command": "conveyor_1_run(\\"forward\\", 13.0)"}', functions)
    assert d.command == "conveyor_1_run('forward', 13)" and d.reason == "go"


@pytest.mark.parametrize(
    "command,code,words",
    [
        ("conveyor_9_run('forward', 13)", "unknown_function", "Did you mean 'conveyor_"),
        ("conveyor_1_run('sideways', 13)", "enum", "acceptable values"),
        ("conveyor_1_run('forward', 99)", "range", "above the maximum"),
        ("conveyor_1_run('forward')", "arity", "missing argument"),
        ("__import__('os')", "unknown_function", "unknown function"),
        ("conveyor_1_run('forward', 13); conveyor_2_run('forward', 13)", "syntax", "not a function call"),
    ],
)
def test_invalid_commands_name_the_problem(lab, command, code, words):
    functions = lab.plant.modules["storage_station"].function_map
    import json

    with pytest.raises(AnswerError) as info:
        parse_decision(json.dumps({"reason": "r", "command": command}), functions)
    assert info.value.code == code
    assert words in str(info.value) and command[:40] in str(info.value)
