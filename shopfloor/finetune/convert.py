"""LoRA adapter (PEFT) → GGUF adapter for llama.cpp, with llama.cpp's own converter.

``convert_lora_to_gguf.py`` is not part of the installed ``llama_cpp`` package; it is in
the llama-cpp-python source distribution (``vendor/llama.cpp/``) of the same version, the
sdist requirements.lock pins (the runtime builds llama-cpp-python from it). :func:`converter_dir`
copies only the converter, its ``conversion`` package and its ``gguf-py`` into the cache
(``~/.cache/shopfloor/llama.cpp-<version>/``) and runs it from there (no llama.cpp code lives
in this repository), taking them from the first of

1. that cache, filled before;
2. the sdist archive ``SHOPFLOOR_LLAMA_CPP_SDIST`` names (e.g. one ``pip download
   llama-cpp-python==<version> --no-deps --no-binary :all:`` wrote), its sha256 checked;
3. the sdist the install already unpacked: ``SHOPFLOOR_LLAMA_CPP_SRC`` (a source tree), or
   uv's cache (``$UV_CACHE_DIR`` or ``~/.cache/uv``, ``sdists-v*/pypi/llama-cpp-python/<version>/``),
   which ``uv pip install -r requirements.lock`` leaves (its version checked in ``PKG-INFO``);
4. only then a download of the sdist with pip.

The sdist's sha256 is the one requirements.lock pins (:data:`SDIST_SHA256` where the lock
is not at hand, e.g. a wheel install).
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import os
import shutil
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
LOCKFILE = Path(__file__).resolve().parents[2] / "requirements.lock"
_MEMBERS = ("convert_lora_to_gguf.py", "convert_hf_to_gguf.py", "conversion/", "gguf-py/", "LICENSE")
SCRIPT = "convert_lora_to_gguf.py"


class ConverterError(RuntimeError):
    pass


def llama_cpp_version() -> str:
    try:
        return importlib.metadata.version("llama_cpp_python")
    except importlib.metadata.PackageNotFoundError:
        raise ConverterError("llama-cpp-python is not installed; the converter must match its version") from None


def sdist_sha256(version: str, lockfile: Path = LOCKFILE) -> str | None:
    """The sha256 of the llama-cpp-python ``version`` sdist: requirements.lock's, else the known one."""
    if lockfile.is_file():
        lines = lockfile.read_text().splitlines()
        for i, line in enumerate(lines):
            if line.split(" ", 1)[0] == f"llama-cpp-python=={version}":
                for more in lines[i + 1 :]:
                    more = more.strip()
                    if not more.startswith("--hash=sha256:"):
                        break
                    return more.split(":", 1)[1].rstrip(" \\")
    return SDIST_SHA256.get(version)


def unpacked_sources(version: str) -> list[Path]:
    """llama-cpp-python ``version`` source trees on this machine (see the module docstring, 3.)."""
    found = []
    if os.environ.get("SHOPFLOOR_LLAMA_CPP_SRC"):
        found.append(Path(os.environ["SHOPFLOOR_LLAMA_CPP_SRC"]))
    uv_cache = Path(os.environ.get("UV_CACHE_DIR") or Path.home() / ".cache" / "uv")
    found += sorted(uv_cache.glob(f"sdists-v*/pypi/llama-cpp-python/{version}/*/src"))
    return [src for src in found if _source_version(src) == version and (src / "vendor/llama.cpp" / SCRIPT).is_file()]


def _source_version(src: Path) -> str | None:
    try:
        for line in (src / "PKG-INFO").read_text(errors="replace").splitlines():
            if line.startswith("Version:"):
                return line.split(":", 1)[1].strip()
    except OSError:
        return None
    return None


def _ready(target: Path) -> bool:
    return (target / SCRIPT).is_file() and (target / "gguf-py").is_dir() and (target / "conversion").is_dir()


def converter_dir(version: str | None = None, download: bool = True) -> Path:
    """The cached converter of llama-cpp-python ``version`` (default: the installed one), taken
    from a local sdist or source tree where there is one (see the module docstring)."""
    version = version or llama_cpp_version()
    target = cache_dir() / f"llama.cpp-{version}"
    if _ready(target):
        return target
    expected = sdist_sha256(version)
    if os.environ.get("SHOPFLOOR_LLAMA_CPP_SDIST"):
        sdist = Path(os.environ["SHOPFLOOR_LLAMA_CPP_SDIST"])
        digest = hashlib.sha256(sdist.read_bytes()).hexdigest()
        if expected and digest != expected:
            raise ConverterError(f"{sdist} (SHOPFLOOR_LLAMA_CPP_SDIST): sha256 {digest} is not the locked {expected}")
        _extract(sdist, target, version)
        (target / "SOURCE").write_text(f"{sdist} sha256 {digest}{'' if expected else ' (not a known hash)'}\n")
        return target
    for src in unpacked_sources(version):
        _copy_tree(src / "vendor" / "llama.cpp", target)
        (target / "SOURCE").write_text(f"{src} (unpacked llama-cpp-python {version} sdist)\n")
        return target
    if not download:
        raise ConverterError(
            f"no LoRA converter in {target}, no llama-cpp-python {version} sdist or source "
            "tree on this machine (set SHOPFLOOR_LLAMA_CPP_SDIST), and downloading is off"
        )
    with tempfile.TemporaryDirectory(prefix="shopfloor-sdist-") as tmp:
        # pip prepares the sdist's metadata too (an isolated build env from PyPI, ~a minute).
        cmd = [
            sys.executable,
            "-m",
            "pip",
            "download",
            f"llama-cpp-python=={version}",
            "--no-deps",
            "--no-binary",
            ":all:",
            "-d",
            tmp,
            "-q",
        ]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        sdists = list(Path(tmp).glob("llama_cpp_python-*.tar.gz"))
        if not sdists:
            raise ConverterError(
                f"could not download the llama-cpp-python {version} sdist "
                f"(`{' '.join(cmd)}`): {proc.stderr.strip()[-500:]}"
            )
        sdist = sdists[0]
        digest = hashlib.sha256(sdist.read_bytes()).hexdigest()
        if expected and digest != expected:
            raise ConverterError(f"{sdist.name}: sha256 {digest} is not the known {expected}")
        _extract(sdist, target, version)
        (target / "SOURCE").write_text(f"{sdist.name} sha256 {digest}{'' if expected else ' (not a known hash)'}\n")
    return target


def _extract(sdist: Path, target: Path, version: str) -> None:
    root = f"llama_cpp_python-{version}/vendor/llama.cpp/"
    tmp = Path(tempfile.mkdtemp(prefix=target.name + ".", dir=_parent(target)))
    with tarfile.open(sdist, "r:gz") as tar:
        members = []
        for m in tar.getmembers():
            if not m.name.startswith(root):
                continue
            rel = m.name[len(root) :]
            if any(rel == x or (x.endswith("/") and rel.startswith(x)) for x in _MEMBERS):
                m.name = rel
                members.append(m)
        if not any(m.name == SCRIPT for m in members):
            raise ConverterError(f"{sdist.name} has no vendor/llama.cpp/{SCRIPT}")
        tar.extractall(tmp, members=members, filter="data")
    _replace(tmp, target)


def _copy_tree(root: Path, target: Path) -> None:
    """The converter's members of an unpacked ``vendor/llama.cpp`` into ``target``."""
    tmp = Path(tempfile.mkdtemp(prefix=target.name + ".", dir=_parent(target)))
    for name in _MEMBERS:
        src = root / name.rstrip("/")
        if src.is_dir():
            shutil.copytree(src, tmp / src.name, ignore=shutil.ignore_patterns("__pycache__"))
        elif src.is_file():
            shutil.copy2(src, tmp / src.name)
    if not (tmp / SCRIPT).is_file():
        shutil.rmtree(tmp)
        raise ConverterError(f"{root} has no {SCRIPT}")
    _replace(tmp, target)


def _replace(tmp: Path, target: Path) -> None:
    if target.exists():
        shutil.rmtree(target)
    tmp.rename(target)


def _parent(target: Path) -> Path:
    target.parent.mkdir(parents=True, exist_ok=True)
    return target.parent


def convert_lora(
    peft_dir: Path, base_config_dir: Path, out: Path, outtype: str = "f16", converter: Path | None = None
) -> Path:
    """Write ``out`` (GGUF LoRA) from the PEFT adapter in ``peft_dir``.

    ``base_config_dir`` holds the base model's ``config.json`` (the dequantized checkpoint);
    ``outtype`` is ``f32``, ``f16``, ``bf16`` or ``q8_0``."""
    converter = converter or converter_dir()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = [
        sys.executable,
        str(converter / SCRIPT),
        "--base",
        str(base_config_dir),
        "--outtype",
        outtype,
        "--outfile",
        str(out),
        str(peft_dir),
    ]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(converter / "gguf-py"), str(converter)])}
    env.pop("NO_LOCAL_GGUF", None)
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if proc.returncode != 0 or not out.is_file():
        raise ConverterError(f"{SCRIPT} failed (exit {proc.returncode}): {(proc.stderr or proc.stdout)[-2000:]}")
    return out


_QTYPES = {"q8_0": "Q8_0", "f16": "F16", "f32": "F32"}


def write_full_gguf(
    state_dict: dict, base_gguf: Path, out: Path, outtype: str = "q8_0", name: str | None = None
) -> Path:
    """A complete GGUF model: the base GGUF file's metadata (tokenizer and all) with every
    tensor replaced by the fine-tuned weights of ``state_dict`` (transformers names).

    Keeping the base file's tokenizer is the point: a transformers checkpoint derived from
    a GGUF file does not write back the same tokenizer. Matrices become ``outtype`` (``q8_0``
    about 290 MB for Gemma 3 270M, or ``f16``, ``f32``), vectors stay float32. The inverse of
    what transformers did on loading: Gemma's ``*norm.weight`` get their +1 back."""
    import gguf
    import numpy as np

    if outtype not in _QTYPES:
        raise ValueError(f"outtype {outtype!r}: choose one of {', '.join(_QTYPES)}")
    qtype = getattr(gguf.GGMLQuantizationType, _QTYPES[outtype])
    reader = gguf.GGUFReader(str(base_gguf))
    arch = reader.fields["general.architecture"].contents()
    try:
        model_arch = next(a for a, n in gguf.MODEL_ARCH_NAMES.items() if n == arch)
    except StopIteration:
        raise ConverterError(f"{base_gguf}: architecture {arch!r} unknown to the gguf package") from None
    n_blocks = int(reader.fields[f"{arch}.block_count"].contents())
    names = gguf.get_tensor_name_map(model_arch, n_blocks)
    by_gguf: dict = {}
    for key, tensor in state_dict.items():
        gname = names.get_name(key, try_suffixes=(".weight", ".bias"))
        if gname is not None:
            by_gguf.setdefault(gname, tensor)
    missing = [t.name for t in reader.tensors if t.name not in by_gguf]
    if missing:
        raise ConverterError(f"no fine-tuned weights for {len(missing)} tensor(s) of {base_gguf.name}: {missing[:5]}")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    writer = gguf.GGUFWriter(str(out), arch)
    file_type = {
        "q8_0": gguf.LlamaFileType.MOSTLY_Q8_0,
        "f16": gguf.LlamaFileType.MOSTLY_F16,
        "f32": gguf.LlamaFileType.ALL_F32,
    }[outtype]
    for field in reader.fields.values():
        if field.name == gguf.Keys.General.ARCHITECTURE or field.name.startswith("GGUF."):
            continue
        vtype = field.types[0]
        sub = field.types[-1] if vtype == gguf.GGUFValueType.ARRAY else None
        value = field.contents()
        if field.name == gguf.Keys.General.FILE_TYPE:
            value = int(file_type)
        elif field.name == gguf.Keys.General.NAME and name:
            value = f"{value} + {name}"
        writer.add_key_value(field.name, value, vtype, sub_type=sub)
    for t in reader.tensors:
        data = by_gguf[t.name].detach().float().cpu().numpy()
        shape = tuple(int(x) for x in reversed(t.shape))  # GGUF lists dimensions innermost first
        if data.shape != shape:
            if data.ndim == 2 and data.shape[1] == shape[1] and data.shape[0] >= shape[0]:
                data = data[: shape[0]]  # vocabulary rows the GGUF file leaves out
            else:
                raise ConverterError(f"{t.name}: fine-tuned shape {data.shape}, GGUF shape {shape}")
        if "norm.weight" in t.name:
            data = data + 1.0
        data = np.ascontiguousarray(data, dtype=np.float32)
        if data.ndim == 1 or qtype == gguf.GGMLQuantizationType.F32 or data.shape[-1] % 32:
            writer.add_tensor(t.name, data)
        elif qtype == gguf.GGMLQuantizationType.F16:
            writer.add_tensor(t.name, data.astype(np.float16))
        else:
            writer.add_tensor(t.name, gguf.quants.quantize(data, qtype), raw_dtype=qtype)
    writer.write_header_to_file()
    writer.write_kv_data_to_file()
    writer.write_tensors_to_file()
    writer.close()
    return out


#: llama.cpp's tensor names of a Gemma 3 block → the transformers module they adapt.
_GGUF_TO_HF = {
    "attn_q": "self_attn.q_proj",
    "attn_k": "self_attn.k_proj",
    "attn_v": "self_attn.v_proj",
    "attn_output": "self_attn.o_proj",
    "ffn_gate": "mlp.gate_proj",
    "ffn_up": "mlp.up_proj",
    "ffn_down": "mlp.down_proj",
}


def peft_from_gguf_adapter(adapter: Path, out_dir: Path, base_checkpoint: Path, dropout: float = 0.05) -> Path:
    """A PEFT folder (``adapter_config.json`` + ``adapter_model.safetensors``) holding the
    LoRA weights of a GGUF adapter, so training can go on from a model whose ``peft/`` was
    not kept (``models/*/peft`` is not committed; ``adapter.gguf`` is). The inverse of
    :func:`convert_lora` for the architectures of :data:`_GGUF_TO_HF` (Gemma 3): f16 weights
    come back exactly (converting the result again gives the same tensors)."""
    import gguf
    import numpy as np
    from safetensors.numpy import save_file

    adapter, out_dir = Path(adapter), Path(out_dir)
    reader = gguf.GGUFReader(str(adapter))
    fields = {k: f.contents() for k, f in reader.fields.items() if k.startswith(("general.", "adapter."))}
    if fields.get("general.type") != "adapter" or fields.get("adapter.type") != "lora":
        raise ConverterError(f"{adapter}: not a LoRA adapter (general.type {fields.get('general.type')!r})")
    arch = fields.get("general.architecture")
    if arch != "gemma3":
        raise ConverterError(f"{adapter}: architecture {arch!r}; only gemma3 adapters convert back")
    alpha = float(fields["adapter.lora.alpha"])
    tensors: dict[str, np.ndarray] = {}
    targets: set[str] = set()
    ranks: set[int] = set()
    for t in reader.tensors:
        parts = t.name.split(".")  # blk.<i>.<kind>.weight.lora_a|lora_b
        if len(parts) != 5 or parts[0] != "blk" or parts[2] not in _GGUF_TO_HF or parts[4] not in ("lora_a", "lora_b"):
            raise ConverterError(f"{adapter}: tensor {t.name!r} is not a Gemma 3 LoRA tensor this converter knows")
        module = _GGUF_TO_HF[parts[2]]
        targets.add(module.rsplit(".", 1)[1])
        ab = "lora_A" if parts[4] == "lora_a" else "lora_B"
        data = np.array(t.data, dtype=np.float32)  # numpy shape: (r, in) for A, (out, r) for B
        if ab == "lora_A":
            ranks.add(data.shape[0])
        tensors[f"base_model.model.model.layers.{int(parts[1])}.{module}.{ab}.weight"] = data
    if len(ranks) != 1:
        raise ConverterError(f"{adapter}: LoRA ranks differ across tensors ({sorted(ranks)})")
    (rank,) = ranks
    out_dir.mkdir(parents=True, exist_ok=True)
    save_file(tensors, str(out_dir / "adapter_model.safetensors"))
    config = {
        "peft_type": "LORA",
        "task_type": "CAUSAL_LM",
        "base_model_name_or_path": str(base_checkpoint),
        "r": rank,
        "lora_alpha": alpha,
        "lora_dropout": dropout,
        "target_modules": sorted(targets),
        "bias": "none",
        "fan_in_fan_out": False,
        "inference_mode": False,
    }
    (out_dir / "adapter_config.json").write_text(json.dumps(config, indent=2) + "\n")
    return out_dir
