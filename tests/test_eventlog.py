"""The event log as memory: order, persistence, recovery after kill -9 and torn writes."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from shopfloor.eventlog import EventLog, EventLogError, export_events, quote_untrusted, unquote
from shopfloor.events import Event

from .conftest import ROOT


def ev(i: int, t: float = 100.0, scope: str = "Cell", text: str | None = None) -> Event:
    return Event(t=t, scope=scope, source="System", text=text or f"event {i}.")


def test_append_stamps_sequence_and_monotonic_time(tmp_path):
    with EventLog(tmp_path / "events.jsonl") as log:
        a = log.append([ev(0, t=10), ev(1, t=12)])
        b = log.append([ev(2, t=11)])  # earlier time: kept in order, never goes backwards
        assert [e.seq for e in a + b] == [0, 1, 2]
        assert [e.t for e in a + b] == [10, 12, 12]
        assert log.last_seq == 2 and len(log) == 3
        assert log.append([]) == []
    lines = (tmp_path / "events.jsonl").read_text().splitlines()
    assert [json.loads(x)["seq"] for x in lines] == [0, 1, 2]


def test_since_and_filtered_scan(tmp_path):
    with EventLog(None) as log:
        log.append([ev(i, scope="A" if i % 3 else "B") for i in range(10)])
        assert [e.seq for e in log.since(6)] == [7, 8, 9]
        assert [e.seq for e in log.since(-1, limit=2)] == [0, 1]
        assert log.since(9) == [] and log.since(50) == []
        events, last, more = log.scan(-1, limit=2, where=lambda e: e.scope == "B")
        assert [e.seq for e in events] == [0, 3] and last == 3 and more
        events, last, more = log.scan(3, limit=2, where=lambda e: e.scope == "B")
        assert [e.seq for e in events] == [6, 9] and last == 9 and not more
        # Nothing matches: the answer still says how far it looked.
        assert log.scan(-1, where=lambda e: False) == ([], 9, False)
        assert log.scan(100) == ([], 9, False)
        assert log.scan(4, limit=3) == (log.since(4)[:3], 7, True)


def test_restart_continues_the_sequence(tmp_path):
    path = tmp_path / "run" / "events.jsonl"
    with EventLog(path) as log:
        log.append([ev(0), ev(1)])
    with EventLog(path) as log:
        assert [e.text for e in log.since(-1)] == ["event 0.", "event 1."]
        assert log.append([ev(2)])[0].seq == 2
    assert [e.seq for e in EventLog.read(path)] == [0, 1, 2]


def test_torn_last_line_is_cut_and_the_sequence_continues(tmp_path):
    path = tmp_path / "events.jsonl"
    with EventLog(path) as log:
        log.append([ev(0), ev(1)])
    whole = path.read_bytes()
    path.write_bytes(whole + ev(2).model_copy(update={"seq": 2}).model_dump_json().encode()[:25])
    assert [e.seq for e in EventLog.read(path)] == [0, 1]  # read-only: ignored, not cut
    with EventLog(path) as log:
        assert log.recovered_torn_bytes == 25 and log.last_seq == 1
        assert log.append([ev(2)])[0].seq == 2
    assert [e.seq for e in EventLog.read(path)] == [0, 1, 2]
    # Garbage ending in a newline at the very end (a crash after a partial page) is cut too.
    path.write_bytes(path.read_bytes() + b"\x00\x00\x00\n")
    with EventLog(path) as log:
        assert log.last_seq == 2


def test_corruption_in_the_middle_is_an_error(tmp_path):
    path = tmp_path / "events.jsonl"
    with EventLog(path) as log:
        log.append([ev(0), ev(1), ev(2)])
    rows = path.read_bytes().split(b"\n")
    rows[1] = b"{not json"
    path.write_bytes(b"\n".join(rows))
    with pytest.raises(EventLogError, match=r"events.jsonl:2: unreadable event line .* line 3"):
        EventLog(path).open()


def test_out_of_order_file_is_an_error(tmp_path):
    path = tmp_path / "events.jsonl"
    path.write_text(ev(0).model_copy(update={"seq": 5}).model_dump_json() + "\n")
    with pytest.raises(EventLogError, match="sequence number 5 where 0 was expected"):
        EventLog(path).open()


def test_append_needs_an_open_log():
    with pytest.raises(EventLogError, match="not open"):
        EventLog(None).append([ev(0)])


def test_export_formats():
    events = [ev(0, t=3600 * 12 + 5).model_copy(update={"seq": 0})]
    assert export_events(events, "lines") == "[Cell][System][12:00:05] event 0.\n"
    assert json.loads(export_events(events, "jsonl"))["seq"] == 0
    assert export_events([], "lines") == ""
    with pytest.raises(ValueError, match="unknown export format"):
        export_events(events, "xml")


def test_quote_and_unquote():
    q = quote_untrusted("a »» b\nc")
    assert q == "«« a ›› b c »»" and unquote(f"x {q} y") == "x a ›› b c y"
    assert len(quote_untrusted("z" * 5000)) == 300 + 6


CHILD = textwrap.dedent("""
    import sys
    from shopfloor.eventlog import EventLog
    from shopfloor.events import Event
    log = EventLog(sys.argv[1], fsync=sys.argv[2] == "fsync").open()
    i = log.last_seq + 1
    while True:
        batch = [Event(t=float(i + k), scope="Cell", source="System", text=f"event {i + k}.")
                 for k in range(3)]
        stamped = log.append(batch)           # returns after write (+ fsync): acknowledged
        print(" ".join(str(e.seq) for e in stamped), flush=True)
        i += 3
""")


def _run_child_and_kill(path: Path, at_least: int, mode: str) -> list[int]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(path), mode], stdout=subprocess.PIPE, env=env, cwd=ROOT, text=True
    )
    acked: list[int] = []
    deadline = time.monotonic() + 20
    try:
        while len(acked) < at_least:
            line = child.stdout.readline()
            assert line, f"the child stopped early (rc={child.poll()})"
            acked.extend(int(x) for x in line.split())
            assert time.monotonic() < deadline, "the child wrote too slowly"
    finally:
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=10)
        child.stdout.close()
    assert child.returncode == -signal.SIGKILL
    return acked


@pytest.mark.parametrize("mode", ["fsync", "flush"])
def test_acknowledged_events_survive_kill_9_and_the_sequence_continues(tmp_path, mode):
    """Both durabilities: a write that reached the OS is not undone by killing the process."""
    path = tmp_path / "events.jsonl"
    acked = _run_child_and_kill(path, at_least=30, mode=mode)
    acked += _run_child_and_kill(path, at_least=30, mode=mode)  # a second life after recovery, killed again
    with EventLog(path) as log:
        seqs = [e.seq for e in log.since(-1)]
        assert seqs == list(range(len(seqs))), "gaps or duplicates after recovery"
        assert set(acked) <= set(seqs), f"acknowledged but lost: {sorted(set(acked) - set(seqs))[:5]}"
        assert len(acked) == len(set(acked)), "a sequence number was handed out twice"
        assert [e.text for e in log.since(-1)] == [f"event {s}." for s in seqs]
        nxt = log.append([ev(0)])[0].seq
        assert nxt == seqs[-1] + 1
