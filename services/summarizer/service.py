"""The summarizer on the bus: follows the whole log; writes a summary when asked and when
an order ends (completed, stopped or failed), published on the summaries key."""

from __future__ import annotations

import zenoh

from services.summarizer.summarizer import Summarizer
from shopfloor.bus.keys import Keys
from shopfloor.bus.logclient import LogWorkerService
from shopfloor.bus.payloads import FINAL_ORDER_STATES, OrderStatus, Summary, decode, encode
from shopfloor.llm.backend import ModelBackend
from shopfloor.plant.loader import LoadedPlant


class SummarizerService(LogWorkerService):
    kind = "summarizer"
    join_timeout = 60.0

    def __init__(
        self,
        session: zenoh.Session,
        keys: Keys,
        loaded: LoadedPlant,
        backend: ModelBackend | None,
        name: str = "summarizer",
        echo=None,
    ) -> None:
        super().__init__(session, keys, name)
        self.summarizer = Summarizer(loaded, backend)
        self._orders: dict[str, str] = {}
        self.summaries: list[Summary] = []
        self.echo = echo

    def _on_start(self) -> None:
        self._pub = self.declare_publisher(self.keys.summaries)
        self.declare_subscriber(self.keys.order_status, lambda s: self._queue.put(("status", s.payload.to_bytes())))
        self.declare_subscriber(self.keys.summary_request, lambda s: self._queue.put(("request", None)))
        self._start_worker(self.summarizer.loaded)

    def _emit(self, order_id: str | None) -> None:
        summary = self.summarizer.summarize(order_id=order_id, order=self._orders.get(order_id or ""))
        self.summaries.append(summary)
        self._pub.put(encode(summary))
        if self.echo:
            self.echo(summary.text)

    def _run(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            kind, value = item
            if kind == "event":
                self.summarizer.observe([value])
            elif kind == "request":
                self._emit(None)
            else:
                status = decode(OrderStatus, value)
                self._orders[status.order_id] = status.text
                if status.state in FINAL_ORDER_STATES:
                    self._emit(status.order_id)
