"""The one place that sets litellm's environment: import litellm only through :func:`load_litellm`.

litellm fetches its model cost map from the network when it is imported unless
``LITELLM_LOCAL_MODEL_COST_MAP`` is set (the Makefile and ``.ci/run`` export it too, for
processes that import litellm some other way). Nothing in this project imports litellm at
module level, so setting the variable here, right before the import, is enough.
"""

from __future__ import annotations

import os
from types import ModuleType

#: The environment litellm is imported with (kept if the caller set it already).
LITELLM_ENV = {"LITELLM_LOCAL_MODEL_COST_MAP": "True"}


def load_litellm() -> ModuleType:
    """The ``litellm`` module, imported with :data:`LITELLM_ENV` (slow on first call: seconds)."""
    for key, value in LITELLM_ENV.items():
        os.environ.setdefault(key, value)
    import litellm

    return litellm
