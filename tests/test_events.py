"""Event lines: format, parse back, tolerate real-log slips; subscriptions."""

from __future__ import annotations

import pytest

from shopfloor.events import (
    Event,
    EventParseError,
    Untrusted,
    format_clock,
    parse_clock,
    parse_event_line,
    parse_event_log,
    subscribed,
)
from shopfloor.plant.models import Selector, Subscription


def test_event_formats_in_the_reference_form():
    e = Event(t=parse_clock("12:04:45"), scope="Cell", source="System", text="S1 sees a carrier.")
    assert e.line() == "[Cell][System][12:04:45] S1 sees a carrier."
    back = parse_event_line(e.line())
    assert (back.scope, back.source, back.clock, back.text) == ("Cell", "System", "12:04:45", "S1 sees a carrier.")


@pytest.mark.parametrize(
    "line,scope,source",
    [
        ("[Robot][ Operator][12:05:05] Robot calls function: load().", "Robot", "Operator"),
        ("[Cell][system][00:01:41] task assigned: x.", "Cell", "System"),
        ("  [ Cell ] [MANAGER] [ 01:02:03 ]  hello", "Cell", "Manager"),
    ],
)
def test_parse_tolerates_spacing_and_case_slips(line, scope, source):
    e = parse_event_line(line)
    assert (e.scope, e.source) == (scope, source)


@pytest.mark.parametrize("line", ["no brackets here", "[a][Robotino][12:00:00] x", "[a][System][25:00:00] x", ""])
def test_parse_rejects_non_event_lines(line):
    with pytest.raises(EventParseError):
        parse_event_line(line)


def test_every_dev_event_line_round_trips(paper_dev):
    n = 0
    for point in paper_dev:
        for line in point["events"].splitlines():
            if not line.strip():
                continue
            e = parse_event_line(line)
            again = parse_event_line(e.line())
            assert again == e
            # The canonical form differs from the source only by normalised source case/spacing.
            assert e.line().replace(" ", "").lower() == line.replace(" ", "").lower()
            n += 1
    assert n > 300


def test_clock_wraps_and_formats():
    assert format_clock(0) == "00:00:00"
    assert format_clock(12 * 3600 + 4 * 60 + 5.9) == "12:04:05"


def test_parse_event_log_numbers_events():
    events = parse_event_log("[A][System][00:00:01] one\n\n[A][System][00:00:02] two\n")
    assert [e.seq for e in events] == [0, 1]


def test_untrusted_text_is_capped():
    u = Untrusted.of("x" * 1000, limit=50)
    assert len(u.untrusted) == 50


def _ev(scope="Cell", source="System", level="control", text="S1 sees a parcel."):
    return Event(t=0, scope=scope, source=source, level=level, text=text)


def test_default_subscription_is_own_scope_control_and_planning():
    sub = Subscription()
    assert subscribed(sub, _ev(), own_scope="Cell")
    assert not subscribed(sub, _ev(scope="Other"), own_scope="Cell")
    assert not subscribed(sub, _ev(level="field"), own_scope="Cell")


def test_subscription_include_any_and_exclude():
    sub = Subscription(
        include=[Selector(scopes=["Robot"]), Selector(patterns=[r"^S1 sees"])], exclude=[Selector(sources=["Manager"])]
    )
    assert subscribed(sub, _ev(scope="Robot", text="docked"))
    assert subscribed(sub, _ev(scope="Cell"))  # matched by pattern
    assert not subscribed(sub, _ev(scope="Cell", text="other"))
    assert not subscribed(sub, _ev(scope="Robot", source="Manager"))
