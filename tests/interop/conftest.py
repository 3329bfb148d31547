from pathlib import Path

import pytest

FIXTURES = Path(__file__).parent / "fixtures"


@pytest.fixture
def fixtures() -> Path:
    return FIXTURES


@pytest.fixture(name="same_ir")
def same_ir_fixture():
    return same_ir


def same_ir(a, b, tol=1e-9, scales=True):
    """Compiled skills equal within float formatting; returns the first difference or None."""
    ja, jb = a.to_json(), b.to_json()
    for k in ("name", "loop", "robot", "robot_type"):
        if ja[k] != jb[k]:
            return f"{k}: {ja[k]!r} vs {jb[k]!r}"
    if len(ja["keyframes"]) != len(jb["keyframes"]):
        return f"{len(ja['keyframes'])} keyframes vs {len(jb['keyframes'])}"
    for ka, kb in zip(ja["keyframes"], jb["keyframes"]):
        for k in ("index", "interp"):
            if ka[k] != kb[k]:
                return f"keyframe {ka['index']} {k}: {ka[k]!r} vs {kb[k]!r}"
        if abs(ka["wait"] - kb["wait"]) > tol:
            return f"keyframe {ka['index']} wait {ka['wait']} vs {kb['wait']}"
        if set(ka["targets"]) != set(kb["targets"]):
            return f"keyframe {ka['index']} joints differ"
        for j, v in ka["targets"].items():
            if abs(v - kb["targets"][j]) > tol:
                return f"keyframe {ka['index']} {j} {v} vs {kb['targets'][j]}"
        if scales:
            for j in set(ka["scales"]) | set(kb["scales"]):
                if abs(ka["scales"].get(j, 1.0) - kb["scales"].get(j, 1.0)) > tol:
                    return f"keyframe {ka['index']} scale {j}"
    return None
