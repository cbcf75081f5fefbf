"""Fine-tuning the embedded model on plant data, and running the result in the embedded runtime.

- :mod:`~shopfloor.llm.catalog` (core, no torch): bases, trained models in ``models/``,
  :func:`adapter_path` and :func:`resolve_local_model` for ``local/<base>+<NAME>``.
- :mod:`~shopfloor.finetune.data` (no torch): cases → prompt/completion token ids with
  the prompt masked, ``--max-tokens`` by showing fewer history events.
- :mod:`~shopfloor.finetune.train`, :mod:`~shopfloor.finetune.model` (torch, transformers,
  peft: ``pip install -e '.[train]'``): the training loop and the base model from its GGUF.
- :mod:`~shopfloor.finetune.convert`: PEFT adapter → GGUF adapter with llama.cpp's converter.
- :func:`finetune_main` (in :mod:`~shopfloor.finetune.main`): the ``shopfloor finetune`` command.
- :mod:`~shopfloor.finetune.sample`: a small dataset walked from the SOP (smoke runs, tests);
  :mod:`~shopfloor.finetune.bench`: seconds per LoRA step and peak memory on the real base.
"""

from __future__ import annotations

from shopfloor.llm.catalog import BASES, LocalModelFiles, adapter_path, resolve_local_model, split_model_name

__all__ = ["BASES", "LocalModelFiles", "adapter_path", "finetune_main", "resolve_local_model", "split_model_name"]


def finetune_main(*args, **kwargs) -> dict:
    """See :func:`shopfloor.finetune.main.finetune_main` (imported lazily: it needs torch)."""
    from shopfloor.finetune.main import finetune_main as _main

    return _main(*args, **kwargs)
