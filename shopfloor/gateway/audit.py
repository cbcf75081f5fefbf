"""The gateway's audit log: one JSON record a line, hash-chained, durable before a command runs.

Every record carries ``seq`` (1, 2, ...), ``prev_hash`` (the hash of the record before it;
64 zeros for the first) and ``hash``: SHA-256 of the record's exact bytes without its own
hash field, or HMAC-SHA256 with a key file (at least 32 bytes, mode 0600) so that whoever
edits the file cannot recompute the chain. A line is written as

    {"k":...,"prev_hash":"...","seq":N,...}  →  {"k":...,"prev_hash":"...","seq":N,...,"hash":"<hex>"}

(keys sorted, no spaces; the hash is appended before the closing brace), so :func:`verify`
checks the bytes on disk, not a re-serialisation. :meth:`AuditLog.append` returns only after
``fsync``; a record that cannot be made durable raises :class:`AuditError`, and the gateway
refuses the command (fail closed). Opening an existing log continues its chain; a torn last
line (a process killed inside a write) is cut off and recorded as such.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import os
import stat
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

GENESIS = "0" * 64
_SUFFIX_LEN = len(',"hash":"') + 64 + len('"}')


class AuditError(RuntimeError):
    """The audit record could not be written durably (or the log is not what it claims)."""


def load_key(path: str | Path) -> bytes:
    """An HMAC key file: at least 32 bytes, readable by its owner only (mode 0600)."""
    p = Path(path)
    try:
        st = p.stat()
    except OSError as exc:
        raise AuditError(f"audit key {p}: {exc.strerror or exc}") from exc
    if st.st_mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise AuditError(f"audit key {p}: mode {stat.S_IMODE(st.st_mode):o}; it must be 0600 (chmod 600 {p})")
    key = p.read_bytes()
    if len(key) < 32:
        raise AuditError(f"audit key {p}: {len(key)} bytes; it needs at least 32")
    return key


def _digest(body: bytes, key: bytes | None) -> str:
    if key is None:
        return hashlib.sha256(body).hexdigest()
    return hmac.new(key, body, hashlib.sha256).hexdigest()


def _body(record: dict[str, Any]) -> bytes:
    return json.dumps(record, sort_keys=True, separators=(",", ":"), ensure_ascii=False, default=str).encode()


def _split(line: bytes) -> tuple[bytes, str] | None:
    """(the record's bytes without its hash, the hash) of one line, or None if it is not one."""
    if len(line) <= _SUFFIX_LEN or not line.endswith(b'"}') or line[-_SUFFIX_LEN:][:9] != b',"hash":"':
        return None
    h = line[-66:-2].decode("ascii", "replace")
    return line[:-_SUFFIX_LEN] + b"}", h


@dataclass
class VerifyResult:
    ok: bool
    records: int  # records that verified, in order from the first
    first_bad: int | None = None  # line number (1-based) of the first record that does not
    why: str = ""
    torn_tail: bool = False  # a partial last line (no newline) follows the last record

    def summary(self, path: str | Path) -> str:
        if self.ok:
            tail = " (a torn last line follows: a write was cut off)" if self.torn_tail else ""
            return f"{path}: {self.records} records, chain intact{tail}"
        return f"{path}: record at line {self.first_bad} does not verify: {self.why} ({self.records} good before it)"


def verify(path: str | Path, key: bytes | None = None) -> VerifyResult:
    """Check every record of the log at ``path``: its hash over its bytes, ``prev_hash`` equal
    to the record before, ``seq`` one more. Names the first record that fails."""
    data = Path(path).read_bytes()
    lines = data.split(b"\n")
    torn = bool(lines and lines[-1])
    if not torn:
        lines = lines[:-1]
    prev, n = GENESIS, 0
    for i, line in enumerate(lines, 1):
        if torn and i == len(lines):
            return VerifyResult(True, n, torn_tail=True)
        part = _split(line)
        if part is None:
            return VerifyResult(False, n, i, "not a hashed record")
        body, h = part
        if not hmac.compare_digest(_digest(body, key), h):
            return VerifyResult(False, n, i, "its hash does not match its bytes (edited, or another key)")
        try:
            rec = json.loads(body)
        except ValueError:
            return VerifyResult(False, n, i, "not JSON")
        if rec.get("prev_hash") != prev:
            return VerifyResult(False, n, i, "prev_hash is not the previous record's hash (deleted or reordered)")
        if rec.get("seq") != n + 1:
            return VerifyResult(False, n, i, f"seq {rec.get('seq')} where {n + 1} was due")
        prev, n = h, n + 1
    return VerifyResult(True, n)


class AuditLog:
    """Append-only, hash-chained, fsync'd (see the module docstring). Thread-safe."""

    def __init__(self, path: str | Path, key: bytes | None = None) -> None:
        self.path = Path(path)
        self.key = key
        self._lock = threading.Lock()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.seq, self.prev = 0, GENESIS
        torn = 0
        if self.path.exists() and self.path.stat().st_size:
            res = verify(self.path, key)
            if not res.ok:
                raise AuditError(res.summary(self.path) + "; it is not continued (move it away to start a new one)")
            data = self.path.read_bytes()
            if res.torn_tail:
                cut = data.rfind(b"\n") + 1
                torn = len(data) - cut
                with open(self.path, "r+b") as f:
                    f.truncate(cut)
                    os.fsync(f.fileno())
                data = data[:cut]
            self.seq = res.records
            if res.records:
                last = data.rstrip(b"\n").rsplit(b"\n", 1)[-1]
                part = _split(last)
                assert part is not None
                self.prev = part[1]
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o600)
        if torn:
            self.append({"kind": "audit_recovered", "torn_bytes": torn})

    def append(self, record: dict[str, Any]) -> dict[str, Any]:
        """Write one record durably (fsync) and return it with ``seq``, ``prev_hash``, ``hash``.
        Raises :class:`AuditError` if it could not be made durable: nothing may then run."""
        with self._lock:
            if self._fd < 0:
                raise AuditError(f"audit log {self.path} is closed")
            rec = {**record, "seq": self.seq + 1, "prev_hash": self.prev}
            body = _body(rec)
            h = _digest(body, self.key)
            line = body[:-1] + b',"hash":"' + h.encode() + b'"}\n'
            try:
                written = os.write(self._fd, line)
                if written != len(line):
                    raise OSError(f"short write ({written} of {len(line)} bytes)")
                os.fsync(self._fd)
            except OSError as exc:
                raise AuditError(f"audit log {self.path}: {exc}") from exc
            self.seq, self.prev = rec["seq"], h
            return {**rec, "hash": h}

    def close(self) -> None:
        with self._lock:
            if self._fd >= 0:
                os.close(self._fd)
                self._fd = -1

    def __enter__(self) -> AuditLog:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_records(path: str | Path) -> list[dict[str, Any]]:
    """The records of a log (complete lines), parsed; for reports (verify first to trust them)."""
    out = []
    for line in Path(path).read_bytes().split(b"\n"):
        if line.strip():
            try:
                out.append(json.loads(line))
            except ValueError:
                continue
    return out
