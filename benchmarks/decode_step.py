"""Where a decoding step of the embedded model goes: the output matrix, the adapter, the rest.

    .venv/bin/python benchmarks/decode_step.py [--rows 262144,66144,16384] [--adapter models/lab4]
        [--context 1500] [--steps 50] [--json out.json]

Each variant is a copy of the base GGUF whose token matrix (tied: the input embedding and the
output projection) keeps only its first ROWS rows, written to a temporary folder; the full
model is the variant with every row. A copy is for timing only: its vocabulary is cut, not
chosen, so it tokenizes other text than the model (do not run agents on it). Every variant
decodes ``--steps`` single tokens after a prompt of ``--context`` tokens, with and without
the adapter, and reports ms per step (llama.cpp's decode, the logits read and the top-64
selection the sampler makes). The fit of step time against rows says what the output matrix
costs per step and what would remain with no output matrix at all: the floor that no
vocabulary pruning goes below.

Needs the ``gguf`` package (the training extra: ``make train-venv``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from shopfloor.llm.local import LOCAL_MODELS  # noqa: E402

_TOKEN_ARRAYS = ("tokenizer.ggml.tokens", "tokenizer.ggml.scores", "tokenizer.ggml.token_type")


def cut_vocabulary(src: Path, dst: Path, rows: int) -> None:
    """Write ``src`` to ``dst`` keeping the first ``rows`` tokens and token-matrix rows."""
    import gguf
    import numpy as np

    reader = gguf.GGUFReader(str(src))
    writer = gguf.GGUFWriter(str(dst), reader.fields["general.architecture"].contents())
    for field in reader.fields.values():
        if field.name == "general.architecture" or field.name.startswith("GGUF."):
            continue
        kind = field.types[0]
        value = field.contents()
        if field.name in _TOKEN_ARRAYS:
            value = value[:rows]
        writer.add_key_value(
            field.name, value, kind, sub_type=field.types[-1] if kind == gguf.GGUFValueType.ARRAY else None
        )

    def data(t):
        return np.asarray(t.data)[:rows] if t.name == "token_embd.weight" else t.data

    for t in reader.tensors:
        d = data(t)
        writer.add_tensor_info(t.name, d.shape, d.dtype, d.nbytes, t.tensor_type)
    writer.write_header_to_file()
    writer.write_kv_data_to_file()
    writer.write_ti_data_to_file()
    for t in reader.tensors:
        writer.write_tensor_data(data(t), tensor_endianess=reader.endianess)
    writer.close()


def time_steps(path: Path, adapter: Path | None, context: int, steps: int, threads: int) -> dict:
    import llama_cpp
    import numpy as np

    extra = {"lora_path": str(adapter)} if adapter else {}
    llm = llama_cpp.Llama(
        str(path), n_ctx=context + steps + 16, n_threads=threads, n_threads_batch=threads, verbose=False, **extra
    )
    try:
        text = "When BG56 detects a carrier at the infeed, run conveyor C1 forward for 13 seconds. " * 200
        tokens = llm.tokenize(text.encode())[:context]
        llm.eval(tokens)
        times = []
        for i in range(steps + 5):
            t0 = time.perf_counter()
            llm.eval([tokens[i]])
            logits = np.ctypeslib.as_array(llama_cpp.llama_get_logits_ith(llm.ctx, -1), shape=(llm.n_vocab(),))
            np.argpartition(-logits, 63)[:64]
            times.append(1000 * (time.perf_counter() - t0))
        times = times[5:]  # the first steps warm the caches
        return {
            "n_vocab": llm.n_vocab(),
            "p50_ms": round(statistics.median(times), 2),
            "mean_ms": round(statistics.fmean(times), 2),
        }
    finally:
        llm.close()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rows", default="262144,66144,16384", help="token-matrix rows of each variant")
    ap.add_argument("--adapter", type=Path, default=ROOT / "models" / "lab4" / "adapter.gguf")
    ap.add_argument("--context", type=int, default=1500)
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    try:
        import gguf  # noqa: F401
    except ImportError:
        print("decode_step.py needs the gguf package: make train-venv", file=sys.stderr)
        return 2
    src = Path(LOCAL_MODELS.get("gemma3-270m")())
    out: dict = {"base": src.name, "context": args.context, "steps": args.steps, "threads": args.threads}
    out["load_avg_start"] = os.getloadavg()
    rows = [int(r) for r in args.rows.split(",")]
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in rows:
            path = Path(tmp) / f"rows{n}.gguf"
            cut_vocabulary(src, path, n)
            for adapter in (args.adapter, None):
                r = time_steps(path, adapter, args.context, args.steps, args.threads)
                r["adapter"] = adapter.parent.name if adapter else None
                results.append(r)
                print(f"rows {r['n_vocab']:>7}  adapter {r['adapter'] or '-':<6} step p50 {r['p50_ms']:6.1f} ms")
            path.unlink()
    out["results"] = results
    # least squares of p50 against rows, with the adapter: ms per 1k rows, and the floor
    with_adapter = [(r["n_vocab"], r["p50_ms"]) for r in results if r["adapter"]]
    if len(with_adapter) >= 2:
        xs, ys = zip(*with_adapter, strict=True)
        mx, my = statistics.fmean(xs), statistics.fmean(ys)
        slope = sum((x - mx) * (y - my) for x, y in with_adapter) / sum((x - mx) ** 2 for x in xs)
        out["ms_per_1k_rows"] = round(1000 * slope, 4)
        out["floor_ms"] = round(my - slope * mx, 2)
        full = max(with_adapter)
        out["output_matrix_share_full"] = round(slope * full[0] / full[1], 3)
        print(
            f"output matrix: {out['ms_per_1k_rows']:.3f} ms per 1k rows, "
            f"{100 * out['output_matrix_share_full']:.0f}% of the full model's step; "
            f"floor with no output matrix {out['floor_ms']:.1f} ms"
        )
    out["load_avg_end"] = os.getloadavg()
    print(f"load average {out['load_avg_start'][0]:.2f} -> {out['load_avg_end'][0]:.2f}")
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
