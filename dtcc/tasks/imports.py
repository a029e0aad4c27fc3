"""Which modules a task id may make dtcc import: none unless the user allows them by name.

``[task] env = "module:Env-vN"`` (gymnasium's syntax) and, for teams, ``"module:function"``
import ``module`` (running its top-level code) and, for teams, call ``function``. A config
or policy file is something people share, so dtcc never does that on a file's word: a
registered id (``CartPole-v1``, ``battlefield``) needs nothing, and an id naming a module is
refused in one line unless the command line allowed that exact module (``dtcc evolve/test
--allow-import MODULE``). The allowance lives in the ``DTCC_ALLOW_IMPORT`` environment
variable (comma-separated module names), so worker processes and a local Dask cluster
inherit it; a remote Dask worker needs it set where it is started.
"""

from __future__ import annotations

import os
from collections.abc import Iterable

from dtcc.errors import ConfigError

__all__ = ["ENV_VAR", "allow_imports", "allowed_imports", "check_import"]

ENV_VAR = "DTCC_ALLOW_IMPORT"
"""The environment variable holding the allowed modules (comma-separated)."""


def allowed_imports() -> frozenset[str]:
    """The modules the user allowed for this process (and its workers)."""
    return frozenset(m.strip() for m in os.environ.get(ENV_VAR, "").split(",") if m.strip())


def allow_imports(modules: Iterable[str]) -> None:
    """Allow ``modules`` for this process and the processes it starts."""
    names = allowed_imports() | {m.strip() for m in modules if m.strip()}
    if names:
        os.environ[ENV_VAR] = ",".join(sorted(names))


def check_import(entry: str, where: str = "task.env") -> str:
    """The module ``entry`` (``module:name``) imports, if the user allowed it; else one line."""
    module = entry.partition(":")[0].strip()
    if module not in allowed_imports():
        raise ConfigError(where, f"{entry!r} would import the Python module {module!r} and "
                          "run its code; dtcc imports no module a file names unless you "
                          f"allow it on the command line: --allow-import {module}")
    return module
