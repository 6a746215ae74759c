"""A package's names imported from their modules when first used (PEP 562).

Examples
--------
>>> namespace = {}
>>> getattr_, dir_ = lazy_names("rootlocus", {"numeric": "approx"}, namespace)
>>> getattr_("numeric").__module__, "numeric" in namespace
('rootlocus.approx', True)
>>> getattr_("nothing")
Traceback (most recent call last):
...
AttributeError: module 'rootlocus' has no attribute 'nothing'
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_names(package: str, names: Mapping[str, str], namespace: dict[str, Any]
               ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The module ``__getattr__`` and ``__dir__`` of ``package``, whose name ``n`` lives in
    its module ``names[n]`` and is imported from there on first use, then kept in
    ``namespace`` (the package's globals)."""

    def __getattr__(name: str) -> Any:
        module_name = names.get(name)
        if module_name is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f".{module_name}", package), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(namespace) | set(names))

    return __getattr__, __dir__


__all__ = ["lazy_names"]
