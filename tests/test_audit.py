"""The gateway's audit log: hash-chained, durable, and every tampering found."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from shopfloor.cli import app
from shopfloor.gateway import AuditError, AuditLog, load_key, verify

from .conftest import ROOT


def _write(path: Path, n: int, key: bytes | None = None) -> None:
    with AuditLog(path, key) as log:
        for i in range(n):
            log.append({"kind": "gate", "call": f"f({i})", "t": float(i)})


def _lines(path: Path) -> list[bytes]:
    return path.read_bytes().splitlines(keepends=True)


def test_an_intact_chain_verifies_and_continues_across_a_restart(tmp_path):
    path = tmp_path / "audit.jsonl"
    _write(path, 3)
    _write(path, 2)  # reopened: the chain goes on
    res = verify(path)
    assert res.ok and res.records == 5
    recs = [json.loads(line) for line in _lines(path)]
    assert [r["seq"] for r in recs] == [1, 2, 3, 4, 5]
    assert all(b["prev_hash"] == a["hash"] for a, b in zip(recs, recs[1:], strict=False))


@pytest.mark.parametrize("how", ["edit", "delete", "reorder", "append_forged"])
def test_tampering_is_found_at_the_first_bad_record(tmp_path, how):
    path = tmp_path / "audit.jsonl"
    _write(path, 5)
    lines = _lines(path)
    if how == "edit":
        lines[2] = lines[2].replace(b"f(2)", b"f(9)")
    elif how == "delete":
        del lines[2]
    elif how == "reorder":
        lines[1], lines[2] = lines[2], lines[1]
    else:  # a record made up with a fresh hash over its own bytes, but not chained
        forged = json.loads(lines[4])
        forged.update(call="f(666)")
        lines.insert(3, json.dumps(forged).encode() + b"\n")
    path.write_bytes(b"".join(lines))
    res = verify(path)
    assert not res.ok and res.first_bad == (2 if how == "reorder" else 3 if how != "append_forged" else 4), res
    with pytest.raises(AuditError, match="does not verify"):
        AuditLog(path)  # a broken log is not continued


def test_hmac_needs_the_key_and_a_key_file_of_mode_0600(tmp_path):
    key_file = tmp_path / "audit.key"
    key_file.write_bytes(os.urandom(32))
    key_file.chmod(0o644)
    with pytest.raises(AuditError, match="0600"):
        load_key(key_file)
    key_file.chmod(0o600)
    key = load_key(key_file)
    short = tmp_path / "short.key"
    short.write_bytes(b"x" * 16)
    short.chmod(0o600)
    with pytest.raises(AuditError, match="at least 32"):
        load_key(short)
    path = tmp_path / "audit.jsonl"
    _write(path, 3, key)
    assert verify(path, key).ok
    assert not verify(path).ok  # plain SHA-256 does not match HMAC records
    assert not verify(path, os.urandom(32)).ok


_WRITER = """
import sys, time
sys.path.insert(0, {root!r})
from shopfloor.gateway import AuditLog
log = AuditLog({path!r})
for i in range(100000):
    log.append({{"kind": "gate", "call": "f(%d)" % i, "pad": "x" * 200}})
    if i == 20:
        print("ready", flush=True)
"""


def test_a_kill_9_leaves_a_chain_that_verifies_up_to_the_last_durable_record(tmp_path):
    path = tmp_path / "audit.jsonl"
    proc = subprocess.Popen(
        [sys.executable, "-c", _WRITER.format(root=str(ROOT), path=str(path))], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout is not None and proc.stdout.readline().strip() == "ready"
    time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    res = verify(path)
    assert res.ok and res.records > 20, res
    # A torn last line (a write cut off) is cut when the log is continued, and recorded.
    with open(path, "ab") as f:
        f.write(b'{"kind":"gate","call":"half')
    assert verify(path).torn_tail
    with AuditLog(path) as log:
        log.append({"kind": "gate", "call": "after"})
    last = json.loads(_lines(path)[-2])
    assert last["kind"] == "audit_recovered" and last["torn_bytes"] > 0
    assert verify(path).ok and not verify(path).torn_tail


def test_cli_audit_verify_names_the_first_bad_record(tmp_path):
    path = tmp_path / "audit.jsonl"
    _write(path, 4)
    runner = CliRunner()
    result = runner.invoke(app, ["audit", "verify", str(tmp_path)])
    assert result.exit_code == 0 and "4 records, chain intact" in result.output
    lines = _lines(path)
    lines[1] = lines[1].replace(b"f(1)", b"f(7)")
    path.write_bytes(b"".join(lines))
    result = runner.invoke(app, ["audit", "verify", str(path)])
    assert result.exit_code == 1 and "line 2" in result.output
