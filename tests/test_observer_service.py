"""The observer on a real Zenoh bus: live events, history, late joiners, gaps, tail, export."""

from __future__ import annotations

import threading

import pytest

from services.observer import (
    EventLogClient,
    EventLogUnavailable,
    ObserverService,
    agent_filter,
    build_observer_service,
    export_log,
    fetch_history,
    log_head,
    query_events,
    tail_log,
)
from shopfloor.bus import RELIABLE, Keys, encode
from shopfloor.bus.payloads import ObservationBatch, StateChange, TaskAssignment
from shopfloor.eventlog import EventLog
from shopfloor.events import parse_clock, parse_event_line
from shopfloor.testing import wait_until

SENSORS = [
    ("inspection_station", "BG56"),
    ("inspection_station", "BG51"),
    ("storage_station", "BG56"),
    ("inspection_station", "BG42"),
    ("robot", None),
]


class Feeder:
    """Publishes synthetic twin observations on keys.observations from the other session."""

    def __init__(self, session, keys: Keys, t0: float):
        self.pub = session.declare_publisher(keys.observations, **RELIABLE)
        self.task_pub = {}
        self.session = session
        self.keys = keys
        self.t = t0
        self.tseq = 0
        self.on: dict[tuple[str, str], bool] = {}

    def wait_matched(self):
        wait_until(lambda: self.pub.matching_status.matching, timeout=10, message="the observer to subscribe")

    def batch(self, n: int) -> ObservationBatch:
        items = []
        for _ in range(n):
            module, comp = SENSORS[self.tseq % 4]
            state = not self.on.get((module, comp), False)
            self.on[(module, comp)] = state
            self.t += 0.25
            items.append(
                StateChange(
                    tseq=self.tseq,
                    t=self.t,
                    module=module,
                    component=comp,
                    field="occupied",
                    old=not state,
                    new=state,
                    data={"object": "workpiece"},
                )
            )
            self.tseq += 1
        return ObservationBatch(items=items)

    def send(self, batches: int, per_batch: int = 3) -> None:
        for _ in range(batches):
            self.pub.put(encode(self.batch(per_batch)))

    def task(self, module: str, text: str) -> None:
        pub = self.task_pub.get(module)
        if pub is None:
            pub = self.task_pub[module] = self.session.declare_publisher(self.keys.tasks(module), **RELIABLE)
            wait_until(lambda: pub.matching_status.matching, timeout=10, message="the observer's task subscriber")
        pub.put(encode(TaskAssignment(order_id="o1", task_id=f"t-{module}", module=module, task=text)))

    def close(self):
        for p in [self.pub, *self.task_pub.values()]:
            p.undeclare()


@pytest.fixture
def bus(zenoh_pair, lab, tmp_path):
    a, b = zenoh_pair
    keys = Keys(lab.plant.name)
    service = build_observer_service(lab, a, keys, tmp_path)
    service.start()
    feeder = Feeder(b, keys, parse_clock(lab.plant.plant.clock_start))
    try:
        feeder.wait_matched()
        yield service, b, keys, feeder
    finally:
        feeder.close()
        service.stop()
        assert not service.errors, service.errors


def test_events_are_logged_published_and_queryable(bus, lab, tmp_path):
    service, b, keys, feeder = bus
    got = []
    with EventLogClient(b, keys, lab) as client:
        client.start(got.append)
        wait_until(client.history_done.is_set, message="the client to read the (empty) history")
        feeder.task("inspection_station", "inspect the workpiece")
        # Different publishers are not ordered with each other on the bus: wait.
        wait_until(lambda: len(service.log) == 3, message="the task events")
        feeder.send(4)
        wait_until(lambda: len(got) == len(service.log) == 15, timeout=10, message="all events live")
    assert [e.seq for e in got] == list(range(len(got)))
    assert got[0].line().startswith("[MES][Manager]")
    assert (tmp_path / "events.jsonl").is_file()
    reply = query_events(b, keys, since_seq=5, limit=3)
    assert [e.seq for e in reply.events] == [6, 7, 8] and reply.more and reply.last_seq == 8
    events, pos = fetch_history(b, keys, agent="robot_operator")
    want = [e for e in service.log.since(-1) if agent_filter(lab, "robot_operator")(e)]
    assert events == want and pos == service.log.last_seq
    assert any(e.text.startswith("BG42 detects") for e in events)
    assert all(e.scope == "Robot" or e.text.startswith("BG42 detects") for e in events)
    assert log_head(b, keys) == service.log.last_seq


def test_unknown_agent_query_is_refused_with_the_known_names(bus):
    _, b, keys, _ = bus
    with pytest.raises(EventLogUnavailable, match="unknown agent 'robot_op'. Did you mean 'robot_operator'"):
        query_events(b, keys, agent="robot_op")


@pytest.mark.parametrize("agent", ["inspection_operator", "robot_operator", None])
def test_late_joiner_gets_history_then_live_without_gap_or_repeat(bus, lab, agent):
    service, b, keys, feeder = bus
    feeder.task("inspection_station", "inspect the workpiece")
    feeder.send(30)
    wait_until(lambda: len(service.log) == 93, timeout=10, message="the first events")
    got = []
    client = EventLogClient(b, keys, lab, agent=agent, page=7)  # small pages: history in many queries
    # Live traffic keeps flowing while the client joins.
    sender = threading.Thread(target=feeder.send, args=(60,))
    sender.start()
    try:
        client.start(got.append)
        sender.join(timeout=20)
        wait_until(lambda: len(service.log) == 93 + 180, timeout=10, message="all events logged")
        assert client.wait_for(service.log.last_seq, timeout=10)
    finally:
        client.stop()
        sender.join(timeout=5)
    sees = agent_filter(lab, agent) if agent else (lambda e: True)
    want = [e for e in service.log.since(-1) if sees(e)]
    assert [e.seq for e in got] == [e.seq for e in want]
    assert got == want
    assert len(want) > 20


def test_lost_live_batches_are_recovered_from_the_log(bus, lab, monkeypatch):
    service, b, keys, feeder = bus
    sent = {"n": 0}
    real = service._publish

    def lossy(events, texts=None):  # drop every other batch, and the last one
        sent["n"] += 1
        if sent["n"] % 2 == 0:
            service._published_seq = events[-1].seq  # logged and queryable, but lost on the wire
            return
        real(events, texts)

    got = []
    client = EventLogClient(b, keys, lab, idle_check_s=0.1)
    client.start(got.append)
    try:
        wait_until(client.history_done.is_set, message="the client to start")
        monkeypatch.setattr(service, "_publish", lossy)
        for i in range(10):
            feeder.send(1)  # one event batch each
            wait_until(lambda: len(service.log) == 3 * (i + 1), message="the batch to be logged")
        assert sent["n"] == 10
        assert client.wait_for(service.log.last_seq, timeout=10)
        assert [e.seq for e in got] == list(range(len(service.log)))
        # The lost batches never arrived live, so they came from the queryable; one query can
        # fill several of them (events seen twice, live and queried, are dropped: `duplicates`).
        assert client.gaps_filled >= 1
    finally:
        client.stop()


def test_restart_continues_the_log_and_clients_resume(zenoh_pair, lab, tmp_path):
    a, b = zenoh_pair
    keys = Keys(lab.plant.name)
    feeder = Feeder(b, keys, parse_clock("12:04:00"))
    try:
        for life in range(2):
            service = ObserverService(a, keys, lab, tmp_path / "events.jsonl")
            with service:
                feeder.wait_matched()
                feeder.send(3)
                wait_until(lambda: len(service.log) == 9 * (life + 1), timeout=10, message="the events")
                wait_until(service.wait_idle, message="the observer to idle")
                events, pos = fetch_history(b, keys, since_seq=4)
                assert [e.seq for e in events] == list(range(5, 9 * (life + 1)))
            assert not service.errors
            wait_until(lambda: not feeder.pub.matching_status.matching, message="the observer to leave")
    finally:
        feeder.close()
    seqs = [e.seq for e in EventLog.read(tmp_path / "events.jsonl")]
    assert seqs == list(range(18))


def test_tail_prints_reference_lines_for_a_scope(bus, lab):
    service, b, keys, feeder = bus
    feeder.send(2)  # before the tail starts: not printed
    wait_until(lambda: len(service.log) == 6, message="the first events")
    printed: list[str] = []
    stop = threading.Event()
    result = {}
    th = threading.Thread(
        target=lambda: result.setdefault(
            "n", tail_log(b, keys, lab, scope="Inspection Station", out=printed.append, stop_event=stop)
        )
    )
    th.start()
    try:
        wait_until(lambda: service.stats["queries"] >= 2, message="the tail to start")
        feeder.send(4)
        wait_until(lambda: len(service.log) == 18, message="the events")
        want = [e.line() for e in service.log.since(5) if e.scope == "Inspection Station"]
        wait_until(lambda: len(printed) >= len(want), timeout=10, message="the tail lines")
    finally:
        stop.set()
        th.join(timeout=10)
    assert printed == want and result["n"] == len(want)
    assert all(parse_event_line(x).scope == "Inspection Station" for x in printed)
    with pytest.raises(KeyError, match="unknown scope 'Inspection'"):
        tail_log(b, keys, lab, scope="Inspection", stop_event=stop)


def test_export_a_run(bus, lab, tmp_path):
    service, b, keys, feeder = bus
    feeder.task("robot", "bring it «« to the user")
    feeder.send(2)
    wait_until(lambda: len(service.log) == 9, message="the events")
    text = export_log(tmp_path, "lines")
    assert text.splitlines() == [e.line() for e in service.log.since(-1)]
    assert "[Robot][Manager]" in text and "«« bring it ‹‹ to the user »»" in text
    jl = export_log(tmp_path / "events.jsonl", "jsonl")
    assert len(jl.splitlines()) == 9
    with pytest.raises(FileNotFoundError, match="no event log here"):
        export_log(tmp_path / "nothing", "lines")
    with pytest.raises(ValueError, match="unknown format"):
        export_log(tmp_path, "csv")


def test_batch_payload_is_the_encoded_event_batch():
    from services.observer.service import batch_payload
    from shopfloor.bus.payloads import EventBatch
    from shopfloor.events import Event

    events = [
        Event(seq=i, t=1.5, scope="Robot", source="System", text=f"x{i}", data={"a": [1, {"b": None}]})
        for i in range(3)
    ]
    assert batch_payload([e.model_dump_json() for e in events]) == encode(EventBatch(events=events))


def test_a_client_that_cannot_keep_up_reports_it_and_still_misses_nothing(bus, lab):
    service, b, keys, feeder = bus
    gate = threading.Event()
    got = []

    def slow(event):
        gate.wait(10)  # the consumer is stuck while the live stream keeps coming
        got.append(event)

    client = EventLogClient(b, keys, lab, max_buffer=4, lag_warning=2, idle_check_s=0.2)
    client.start(slow)
    try:
        wait_until(client.history_done.is_set, message="the client to start")
        feeder.send(1)
        wait_until(lambda: len(service.log) == 3, message="the first batch")
        for i in range(12):
            feeder.send(1)
            wait_until(lambda: len(service.log) == 3 * (i + 2), message="a batch")
        wait_until(lambda: client.overruns >= 1, message="the client to notice it is behind")
        assert client.lagging
        gate.set()
        assert client.wait_for(service.log.last_seq, timeout=10)
        assert [e.seq for e in got] == list(range(len(service.log)))
        wait_until(lambda: not client.lagging, message="the lag flag to clear")
    finally:
        gate.set()
        client.stop()
