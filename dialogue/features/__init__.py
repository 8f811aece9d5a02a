"""Sociolinguistic features of an utterance (the paper's "Additional Module").

A feature is any object with a `name` and `analyse(text) -> dict`; `analyse(text)` merges the
outputs of every registered feature, e.g. {"dop": 0.83, "politeness": 1}. Adding a feature is
adding one module to this package that defines `FEATURE` (found automatically), or calling
`register(obj)` at run time. A feature that fails is reported under "feature_errors", never
raised: the dialogue must go on without it."""
from __future__ import annotations

import importlib
import logging
import pkgutil
import threading
from typing import Any, Protocol, runtime_checkable

__all__ = ["Feature", "register", "unregister", "registered", "analyse"]
log = logging.getLogger(__name__)


@runtime_checkable
class Feature(Protocol):
    name: str

    def analyse(self, text: str) -> dict[str, Any]: ...


_LOCK = threading.Lock()
_REGISTRY: dict[str, Feature] = {}
_DISCOVERED = False


def register(feature: Feature) -> Feature:
    """Add a feature; a second feature with the same name is an error (outputs would clash)."""
    if not isinstance(feature, Feature) or not isinstance(feature.name, str) or not feature.name:
        raise TypeError("a feature needs a non-empty str `name` and an `analyse(text) -> dict` method")
    with _LOCK:
        if feature.name in _REGISTRY and _REGISTRY[feature.name] is not feature:
            raise ValueError(f"a feature named {feature.name!r} is already registered")
        _REGISTRY[feature.name] = feature
    return feature


def unregister(name: str) -> None:
    with _LOCK:
        _REGISTRY.pop(name, None)


def _discover() -> None:
    """Register FEATURE of every module of this package, once."""
    global _DISCOVERED
    if _DISCOVERED:
        return
    with _LOCK:
        if _DISCOVERED:
            return
        mods = sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))
        found = []
        for name in mods:
            feature = getattr(importlib.import_module(f"{__name__}.{name}"), "FEATURE", None)
            if feature is not None:
                found.append(feature)
        _DISCOVERED = True
    for feature in found:
        register(feature)


def registered() -> list[str]:
    _discover()
    with _LOCK:
        return list(_REGISTRY)


def analyse(text: object) -> dict[str, Any]:
    """Every registered feature's output merged into one dict (in registration order)."""
    _discover()
    with _LOCK:
        features = list(_REGISTRY.values())
    text = "" if text is None else text if isinstance(text, str) else str(text)
    out: dict[str, Any] = {}
    for feature in features:
        try:
            result = feature.analyse(text)
            if not isinstance(result, dict):
                raise TypeError(f"analyse() returned {type(result).__name__}, not dict")
            out.update(result)
        except Exception as exc:  # noqa: BLE001 - one broken feature must not stop the dialogue
            log.warning("feature %s failed: %s", feature.name, exc)
            out.setdefault("feature_errors", {})[feature.name] = f"{type(exc).__name__}: {exc}"
    return out
