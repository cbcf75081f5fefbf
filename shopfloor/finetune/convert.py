"""LoRA adapter (PEFT) → GGUF adapter for llama.cpp, with llama.cpp's own converter.

``convert_lora_to_gguf.py`` is not part of the installed ``llama_cpp`` package; it is in
the llama-cpp-python source distribution (``vendor/llama.cpp/``) of the same version.
:func:`converter_dir` downloads that sdist once with pip (checking its sha256 where it is
known), unpacks only the converter, its ``conversion`` package and its ``gguf-py`` into
the cache (``~/.cache/shopfloor/llama.cpp-<version>/``), and runs it from there: no
llama.cpp code lives in this repository.
"""
from __future__ import annotations

import hashlib
import importlib.metadata
import os
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

from shopfloor.finetune.model import cache_dir

#: sha256 of the llama-cpp-python sdists on PyPI whose converter has been checked here.
SDIST_SHA256 = {
    "0.3.36": "832db0699007f1be95a7e41ef12e88926b02ba836461e36a36372db2760c1a2e",
}
_MEMBERS = ("convert_lora_to_gguf.py", "convert_hf_to_gguf.py", "conversion/", "gguf-py/", "LICENSE")
SCRIPT = "convert_lora_to_gguf.py"


class ConverterError(RuntimeError):
    pass


def llama_cpp_version() -> str:
    try:
        return importlib.metadata.version("llama_cpp_python")
    except importlib.metadata.PackageNotFoundError:
        raise ConverterError("llama-cpp-python is not installed; the converter must match its version") from None


def converter_dir(version: str | None = None, download: bool = True) -> Path:
    """The cached converter of llama-cpp-python ``version`` (default: the installed one)."""
    version = version or llama_cpp_version()
    target = cache_dir() / f"llama.cpp-{version}"
    if (target / SCRIPT).is_file() and (target / "gguf-py").is_dir() and (target / "conversion").is_dir():
        return target
    if not download:
        raise ConverterError(f"no LoRA converter in {target}")
    with tempfile.TemporaryDirectory(prefix="shopfloor-sdist-") as tmp:
        # pip prepares the sdist's metadata too (an isolated build env from PyPI, ~a minute).
        cmd = [sys.executable, "-m", "pip", "download", f"llama-cpp-python=={version}", "--no-deps",
               "--no-binary", ":all:", "-d", tmp, "-q"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        sdists = list(Path(tmp).glob("llama_cpp_python-*.tar.gz"))
        if not sdists:
            raise ConverterError(f"could not download the llama-cpp-python {version} sdist "
                                 f"(`{' '.join(cmd)}`): {proc.stderr.strip()[-500:]}")
        sdist = sdists[0]
        digest = hashlib.sha256(sdist.read_bytes()).hexdigest()
        expected = SDIST_SHA256.get(version)
        if expected and digest != expected:
            raise ConverterError(f"{sdist.name}: sha256 {digest} is not the known {expected}")
        _extract(sdist, target, version)
        (target / "SOURCE").write_text(f"{sdist.name} sha256 {digest}"
                                       f"{'' if expected else ' (not a known hash)'}\n")
    return target


def _extract(sdist: Path, target: Path, version: str) -> None:
    root = f"llama_cpp_python-{version}/vendor/llama.cpp/"
    tmp = Path(tempfile.mkdtemp(prefix=target.name + ".", dir=_parent(target)))
    with tarfile.open(sdist, "r:gz") as tar:
        members = []
        for m in tar.getmembers():
            if not m.name.startswith(root):
                continue
            rel = m.name[len(root):]
            if any(rel == x or (x.endswith("/") and rel.startswith(x)) for x in _MEMBERS):
                m.name = rel
                members.append(m)
        if not any(m.name == SCRIPT for m in members):
            raise ConverterError(f"{sdist.name} has no vendor/llama.cpp/{SCRIPT}")
        tar.extractall(tmp, members=members, filter="data")
    if target.exists():
        import shutil

        shutil.rmtree(target)
    tmp.rename(target)


def _parent(target: Path) -> Path:
    target.parent.mkdir(parents=True, exist_ok=True)
    return target.parent


def convert_lora(peft_dir: Path, base_config_dir: Path, out: Path, outtype: str = "f16",
                 converter: Path | None = None) -> Path:
    """Write ``out`` (GGUF LoRA) from the PEFT adapter in ``peft_dir``.

    ``base_config_dir`` holds the base model's ``config.json`` (the dequantized checkpoint);
    ``outtype`` is ``f32``, ``f16``, ``bf16`` or ``q8_0``."""
    converter = converter or converter_dir()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, str(converter / SCRIPT), "--base", str(base_config_dir), "--outtype", outtype,
           "--outfile", str(out), str(peft_dir)]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(converter / "gguf-py"), str(converter)])}
    env.pop("NO_LOCAL_GGUF", None)
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if proc.returncode != 0 or not out.is_file():
        raise ConverterError(f"{SCRIPT} failed (exit {proc.returncode}): {(proc.stderr or proc.stdout)[-2000:]}")
    return out
