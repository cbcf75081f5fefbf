"""Function calls: parse with ast, validate against the module, canonical equality."""

from __future__ import annotations

import builtins

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shopfloor.calls import (
    CallError,
    bind_call,
    calls_equal,
    calls_match_lenient,
    canonical_text,
    parse_and_bind,
    parse_call,
)


@pytest.fixture(scope="module")
def storage(lab):
    return lab.plant.modules["storage_station"].function_map


@pytest.fixture(scope="module")
def cnc(lab):
    return lab.plant.modules["cnc_station"].function_map


def test_parse_positional_and_keyword():
    c = parse_call("f('a', 2, k=3.5)")
    assert (c.name, c.args, c.kwargs) == ("f", ("a", 2), (("k", 3.5),))


def test_log_style_trailing_full_stop_is_accepted(storage):
    assert parse_and_bind("conveyor_1_run('forward', 13).", storage).canonical() == "conveyor_1_run('forward', 13)"


@pytest.mark.parametrize(
    "a,b",
    [
        ("conveyor_1_run('forward', 13)", 'conveyor_1_run("forward",13.0)'),
        ("conveyor_1_run('forward', 13)", "conveyor_1_run(direction='forward', time=13)"),
        ("conveyor_1_run('forward', 13)", "  conveyor_1_run( 'forward' , time = 13 )  "),
    ],
)
def test_equal_calls_have_one_canonical_form(storage, a, b):
    assert calls_equal(a, b, storage)


def test_keyword_style_functions_print_keywords(cnc):
    text = "run_CNC('drill', 1200, 1, 12)"
    assert (
        parse_and_bind(text, cnc).canonical()
        == "run_CNC(tool='drill', spindle_rpm=1200, cutting_depth=1, cutting_length=12)"
    )
    assert calls_equal(text, "run_CNC(tool='drill', spindle_rpm=1200, cutting_depth=1.0, cutting_length=12)", cnc)


def test_different_calls_differ(storage):
    assert not calls_equal("conveyor_1_run('forward', 13)", "conveyor_1_run('forward', 8)", storage)
    assert not calls_equal("conveyor_1_run('forward', 13)", "conveyor_2_run('forward', 13)", storage)


def test_lenient_ignores_free_text_only(storage):
    assert calls_match_lenient("alert_to_supervisor('Holder H1 failure')", "alert_to_supervisor('H1 stuck')", storage)
    assert not calls_match_lenient("robot_arm_pick('A_13')", "robot_arm_pick('A_12')", storage)
    assert not calls_equal("alert_to_supervisor('Holder H1 failure')", "alert_to_supervisor('H1 stuck')", storage)


@pytest.mark.parametrize(
    "text,code",
    [
        ("conveyor_9_run('forward', 13)", "unknown_function"),
        ("conveyor_1_run('forward')", "arity"),
        ("conveyor_1_run('forward', 13, 4)", "arity"),
        ("conveyor_1_run('forward', 13, speed=2)", "arity"),
        ("conveyor_1_run('forward', time=13, direction='reverse')", "arity"),
        ("conveyor_1_run(13, 'forward')", "type"),
        ("conveyor_1_run('sideways', 13)", "enum"),
        ("conveyor_1_run('forward', 600)", "range"),
        ("robot_arm_pick('Z_99')", "enum"),
        ("alert_to_supervisor('" + "x" * 500 + "')", "range"),
        ("navigate_to('user')", "unknown_function"),  # another module's function
        ("__import__('os').system('true')", "syntax"),
        ("conveyor_1_run(*['forward', 13])", "syntax"),
        ("conveyor_1_run('forward', 1+2)", "syntax"),
        ("a(); b()", "syntax"),
        ("", "syntax"),
    ],
)
def test_invalid_calls_get_a_distinct_readable_error(storage, text, code):
    with pytest.raises(CallError) as info:
        parse_and_bind(text, storage)
    assert info.value.code == code
    assert str(info.value)


def test_did_you_mean_for_near_miss(storage):
    with pytest.raises(CallError, match="Did you mean 'conveyor_1_run'"):
        parse_and_bind("conveyor1_run('forward', 13)", storage)


def test_canonical_text_without_functions_normalises_spelling():
    assert canonical_text('f( "a",13.0 )') == "f('a', 13)"


_EXECUTED: list[str] = []


def _sf_boom(*args):  # reachable only if some text were evaluated as code
    _EXECUTED.append(repr(args))
    return 0


_INJECTIONS = st.sampled_from(
    [
        "_sf_boom()",
        "f(_sf_boom())",
        "f(x=_sf_boom())",
        "f([_sf_boom()])",
        "f(lambda: _sf_boom())",
        "f(*_sf_boom())",
        "(_sf_boom(), f())",
        "f('a', 2); _sf_boom()",
        "f(__import__('os'))",
        "f(_sf_boom() if 1 else 0)",
        "f(1)(_sf_boom())",
        "f.__class__(_sf_boom())",
    ]
)


@settings(max_examples=400, deadline=None)
@given(
    st.one_of(st.text(max_size=200), st.tuples(st.text(max_size=20), _INJECTIONS, st.text(max_size=20)).map("".join))
)
def test_parsing_never_raises_anything_but_call_error_and_never_executes(text):
    builtins._sf_boom = _sf_boom
    try:
        try:
            parse_call(text)
        except CallError:
            pass
    finally:
        del builtins._sf_boom
    assert _EXECUTED == []


@settings(max_examples=300, deadline=None)
@given(
    st.from_regex(r"[a-z_]{1,12}\((('[a-z ]{0,8}'|-?[0-9]{1,4}(\.[0-9]{1,2})?|True|None)(, )?){0,3}\)", fullmatch=True)
)
def test_call_like_strings_parse_or_fail_cleanly(lab, text):
    fm = lab.plant.modules["storage_station"].function_map
    try:
        bind_call(parse_call(text), fm)
    except CallError:
        pass
