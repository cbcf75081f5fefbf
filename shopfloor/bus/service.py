"""Base class of every Shopfloor service.

A service gets its typed config and an open Zenoh session injected; the constructor does
no I/O. ``start()`` declares what it needs (each declaration is undone by ``stop()``,
in reverse order) and a liveliness token while it runs. Exceptions raised in Zenoh
callbacks are swallowed by the library, so :meth:`Service.guard` wraps callbacks and
reports them.
"""

from __future__ import annotations

import logging
import threading
import traceback
from collections.abc import Callable
from typing import Any

import zenoh

from shopfloor.bus.keys import Keys

log = logging.getLogger("shopfloor")

RELIABLE = dict(congestion_control=zenoh.CongestionControl.BLOCK, reliability=zenoh.Reliability.RELIABLE)


class Service:
    kind: str = "service"

    def __init__(self, session: zenoh.Session, keys: Keys, name: str | None = None) -> None:
        self.session = session
        self.keys = keys
        self.name = name or self.kind
        self._declared: list[Any] = []
        self._running = False
        self.errors: list[str] = []
        self._lock = threading.Lock()

    # --- lifecycle -----------------------------------------------------------------
    def start(self) -> Service:
        if self._running:
            return self
        self._running = True
        try:
            self._on_start()
            self._declared.append(self.session.liveliness().declare_token(self.keys.alive(self.kind, self.name)))
        except BaseException:
            self.stop()
            raise
        return self

    def stop(self) -> None:
        if not self._running:
            return
        self._running = False
        try:
            self._on_stop()
        finally:
            while self._declared:
                entity = self._declared.pop()
                try:
                    entity.undeclare()
                except Exception as exc:  # a closed session already dropped it
                    log.debug("undeclare failed: %s", exc)

    @property
    def running(self) -> bool:
        return self._running

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    # --- for subclasses ------------------------------------------------------------
    def _on_start(self) -> None:
        """Declare publishers, subscribers, queryables (use the ``declare_*`` helpers)."""

    def _on_stop(self) -> None:
        """Stop threads; declarations are undone by the base class."""

    def guard(self, fn: Callable[..., Any]) -> Callable[..., Any]:
        """Wrap a Zenoh callback so its exceptions are logged and kept in ``errors``."""

        def wrapped(*args: Any) -> Any:
            try:
                return fn(*args)
            except Exception:
                msg = (
                    f"{self.kind}/{self.name}: error in callback {getattr(fn, '__name__', fn)}:\n"
                    f"{traceback.format_exc()}"
                )
                log.error(msg)
                with self._lock:
                    self.errors.append(msg)
                return None

        return wrapped

    def declare_publisher(self, key: str) -> zenoh.Publisher:
        pub = self.session.declare_publisher(key, **RELIABLE)
        self._declared.append(pub)
        return pub

    def declare_subscriber(self, key: str, callback: Callable[[zenoh.Sample], Any]) -> zenoh.Subscriber:
        sub = self.session.declare_subscriber(key, self.guard(callback))
        self._declared.append(sub)
        return sub

    def watch_alive(self, kind: str, on_alive: Callable[[str], Any]) -> Any:
        """Call ``on_alive(name)`` for each service of ``kind`` that is alive now or comes alive
        (e.g. to register again with a twin that started after this service)."""

        def on_sample(sample: zenoh.Sample) -> None:
            if sample.kind == zenoh.SampleKind.PUT:
                on_alive(str(sample.key_expr).rsplit("/", 1)[-1])

        sub = self.session.liveliness().declare_subscriber(
            self.keys.alive_of(kind), self.guard(on_sample), history=True
        )
        self._declared.append(sub)
        return sub

    def declare_queryable(self, key: str, callback: Callable[[zenoh.Query], Any]) -> zenoh.Queryable:
        q = self.session.declare_queryable(key, self.guard(callback))
        self._declared.append(q)
        return q
