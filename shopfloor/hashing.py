"""The short digest that names a text: prompts in decisions, prefixes in the model's KV cache."""

from __future__ import annotations

import hashlib


def digest(text: str) -> str:
    """The first 16 hex digits of the SHA-256 of ``text`` (UTF-8): equal texts, equal digests."""
    return hashlib.sha256(text.encode()).hexdigest()[:16]
