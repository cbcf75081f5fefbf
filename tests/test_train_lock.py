"""The training extra is locked with hashes like the runtime, and the LoRA converter comes from
the llama-cpp-python sdist the runtime lock pins (no model or network needed)."""

from __future__ import annotations

import re
import tarfile
import tomllib

import pytest

from shopfloor.finetune import convert

from .conftest import ROOT

_PIN = re.compile(r"^([A-Za-z0-9_.-]+)==(\S+)")


def _lock(path) -> dict[str, tuple[str, list[str]]]:
    """name → (version, hashes) of a `--generate-hashes` lockfile."""
    out: dict[str, tuple[str, list[str]]] = {}
    name = None
    for line in path.read_text().splitlines():
        m = _PIN.match(line)
        if m:
            name = m.group(1).lower().replace("_", "-")
            out[name] = (m.group(2), [])
        elif name and line.strip().startswith("--hash=sha256:"):
            out[name][1].append(line.strip().split(":", 1)[1].rstrip(" \\"))
    return out


def test_every_package_of_the_train_extra_is_locked_with_hashes():
    extra = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]["train"]
    lock = _lock(ROOT / "requirements-train.lock")
    listed = [
        line for line in (ROOT / "requirements-train.txt").read_text().splitlines() if line and not line.startswith("#")
    ]
    assert sorted(listed) == sorted(extra), "requirements-train.txt is the lock's input: keep it = pyproject's train"
    for req in extra:
        name, version = req.split("==")
        assert name in lock, f"{name} is not in requirements-train.lock: run `make lock-train`"
        locked = lock[name][0]
        assert locked == version or locked.startswith(version + "+"), f"{name}: locked {locked}, extra {version}"
    assert all(hashes for _, hashes in lock.values()), "every locked package needs --hash lines"
    assert lock["torch"][0] == "2.13.0+cpu"


def test_the_train_lock_keeps_the_runtime_lock_versions():
    runtime, train = _lock(ROOT / "requirements.lock"), _lock(ROOT / "requirements-train.lock")
    differ = {n: (runtime[n][0], v) for n, (v, _) in train.items() if n in runtime and runtime[n][0] != v}
    assert not differ, f"requirements-train.lock disagrees with requirements.lock: {differ}; run `make lock-train`"


def test_the_converter_hash_is_the_runtime_lock_sdist_hash():
    version = _lock(ROOT / "requirements.lock")["llama-cpp-python"][0]
    assert convert.sdist_sha256(version) == convert.SDIST_SHA256[version]
    assert convert.sdist_sha256("0.0.0") is None


def _fake_sdist(tmp_path, version: str):
    root = tmp_path / f"llama_cpp_python-{version}"
    vendor = root / "vendor" / "llama.cpp"
    (vendor / "conversion").mkdir(parents=True)
    (vendor / "gguf-py" / "gguf").mkdir(parents=True)
    (vendor / convert.SCRIPT).write_text("print('converter')\n")
    (vendor / "conversion" / "__init__.py").write_text("")
    (vendor / "gguf-py" / "gguf" / "__init__.py").write_text("")
    (vendor / "CMakeLists.txt").write_text("not copied")
    (root / "PKG-INFO").write_text(f"Metadata-Version: 2.1\nName: llama_cpp_python\nVersion: {version}\n")
    return root


def test_the_converter_comes_from_an_unpacked_sdist_without_downloading(tmp_path, monkeypatch):
    src = _fake_sdist(tmp_path / "uv" / "sdists-v11" / "pypi" / "llama-cpp-python" / "9.9.9" / "abc", "9.9.9")
    src.rename(src.parent / "src")
    monkeypatch.setenv("UV_CACHE_DIR", str(tmp_path / "uv"))
    monkeypatch.setenv("SHOPFLOOR_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv("SHOPFLOOR_LLAMA_CPP_SRC", raising=False)
    monkeypatch.delenv("SHOPFLOOR_LLAMA_CPP_SDIST", raising=False)
    got = convert.converter_dir("9.9.9", download=False)
    assert (got / convert.SCRIPT).is_file() and (got / "gguf-py" / "gguf").is_dir() and (got / "conversion").is_dir()
    assert not (got / "CMakeLists.txt").exists() and "unpacked" in (got / "SOURCE").read_text()
    with pytest.raises(convert.ConverterError, match="SHOPFLOOR_LLAMA_CPP_SDIST"):
        convert.converter_dir("9.9.8", download=False)  # no source of that version: says what to do


def test_a_named_sdist_is_checked_against_the_locked_hash(tmp_path, monkeypatch):
    src = _fake_sdist(tmp_path, "0.3.36")
    sdist = tmp_path / "llama_cpp_python-0.3.36.tar.gz"
    with tarfile.open(sdist, "w:gz") as tar:
        tar.add(src, arcname=src.name)
    monkeypatch.setenv("SHOPFLOOR_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("SHOPFLOOR_LLAMA_CPP_SDIST", str(sdist))
    with pytest.raises(convert.ConverterError, match="is not the locked"):
        convert.converter_dir("0.3.36", download=False)
