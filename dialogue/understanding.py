"""The understanding step of a chat turn as one unit: which path answers (`info`, the self-report
of `python -m dialogue.nlu --info` and the web page's /web/health) and `warm_up` (load the NLU
and the politeness scorer in parallel threads). See docs/speed.md."""
from __future__ import annotations

import sys
import threading
import time
from typing import Any

__all__ = ["info", "warm_up"]


def info() -> dict[str, Any]:
    """{"configured": "fast" | "reference", "encoder_backend", "nlu", "politeness", "onnx_file",
    "torch_imported", "sklearn_imported"}: what is configured and what the loaded models actually run. Loads nothing."""
    import dialogue.nlu as nlu
    import dialogue.politeness as politeness
    from models import encoder
    try:
        backend = encoder.backend()
    except ValueError as e:
        return {"configured": "invalid", "error": str(e)}
    out: dict[str, Any] = {"configured": "fast" if backend != "torch" else "reference", "encoder_backend": backend,
                           "nlu": nlu.get_nlu().info() if nlu.is_loaded() else "not loaded",
                           "politeness": politeness.info() if politeness.is_loaded() else "not loaded"}
    if backend != "torch":
        from models.encoder_onnx import FIX, problem
        why = problem(encoder.KIND[backend])
        out["onnx_file"] = "ok" if why is None else f"{why}: {FIX}"
    out["torch_imported"] = "torch" in sys.modules
    out["sklearn_imported"] = "sklearn" in sys.modules
    return out


def warm_up() -> float:
    """Load both models (in parallel threads); the seconds it took. Errors are raised here."""
    import dialogue.nlu as nlu
    import dialogue.politeness as politeness
    t0 = time.perf_counter()
    errors: list[BaseException] = []

    def run(fn) -> None:
        try:
            fn()
        except BaseException as e:  # noqa: BLE001 - re-raised below
            errors.append(e)

    worker = threading.Thread(target=run, args=(politeness.get_scorer,), daemon=True)
    worker.start()
    run(nlu.get_nlu)
    worker.join()
    if errors:
        raise errors[0]
    return time.perf_counter() - t0
