"""Tokenizers for training: the embedded runtime's own (llama.cpp) or a transformers one.

For a GGUF base, :class:`LlamaCppTokenizer` tokenizes with llama.cpp itself (the
vocabulary only, loaded in well under a second), so training sees the very token ids the
runtime will feed the model. :class:`HFTokenizer` wraps any transformers tokenizer (tests
use a tiny one).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path


class LlamaCppTokenizer:
    """llama.cpp's tokenizer of a GGUF file, as ``shopfloor.llm.local`` calls it (``special=False``)."""

    def __init__(self, gguf: Path) -> None:
        from llama_cpp import Llama

        self._llama = Llama(model_path=str(gguf), vocab_only=True, verbose=False)
        self.eos_id = int(self._llama.token_eos())
        self.bos_id = int(self._llama.token_bos())

    def encode(self, text: str, bos: bool = False) -> list[int]:
        return list(self._llama.tokenize(text.encode("utf-8"), add_bos=bos, special=False))

    def decode(self, ids: Sequence[int]) -> str:
        return self._llama.detokenize(list(ids)).decode("utf-8", errors="replace")

    def close(self) -> None:
        if self._llama is not None:
            self._llama.close()
            self._llama = None


class HFTokenizer:
    """A transformers tokenizer; BOS is the tokenizer's ``bos_token_id``."""

    def __init__(self, tokenizer) -> None:
        self.tokenizer = tokenizer
        if tokenizer.eos_token_id is None:
            raise ValueError("the tokenizer has no EOS token; training needs one to end answers")
        self.eos_id = int(tokenizer.eos_token_id)
        self.bos_id = tokenizer.bos_token_id

    def encode(self, text: str, bos: bool = False) -> list[int]:
        ids = list(self.tokenizer.encode(text, add_special_tokens=False))
        return ([self.bos_id] if bos and self.bos_id is not None else []) + ids

    def decode(self, ids: Sequence[int]) -> str:
        return self.tokenizer.decode(list(ids), skip_special_tokens=True)

    def close(self) -> None:
        pass
