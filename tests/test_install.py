"""The install that `make run` / `make test` perform on a fresh machine really works."""
import importlib


def test_torch_is_the_pinned_cpu_build():
    import torch

    assert torch.__version__.startswith("2.13.0")
    assert not torch.cuda.is_available()


def test_pybullet_runs_in_direct_mode():
    import pybullet as p

    cid = p.connect(p.DIRECT)
    try:
        body = p.createMultiBody(baseCollisionShapeIndex=p.createCollisionShape(p.GEOM_BOX, halfExtents=[1, 1, 1], physicsClientId=cid), physicsClientId=cid)
        assert p.getNumBodies(physicsClientId=cid) == 1
        assert body == 0
    finally:
        p.disconnect(cid)


def test_snips_native_parts_load_on_py311():
    for name in ("snips_nlu", "snips_nlu_utils", "snips_nlu_parsers"):
        importlib.import_module(name)
    from snips_nlu_utils import normalize

    assert normalize("Éducation") == "education"
