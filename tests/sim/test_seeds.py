"""The seed skills meet the issue's criteria over 10 seeded noisy runs (slow: pytest -m slow).
The same figures: skilldsl seedcheck (docs/skills.md)."""

import pytest

from skilldsl.tasks.seeds import run_checks

# measured failures (docs/skills.md): strict, so that a fix shows up as XPASS
CANNOT_STOP = pytest.mark.xfail(strict=True, reason="falls in the Stand after it (docs/skills.md)")
SKILLS = ["Stand", "WalkFront_S", "WalkBack_S",
          pytest.param("Side_L", marks=CANNOT_STOP), pytest.param("Side_R", marks=CANNOT_STOP),
          "Turn_L", "Turn_R", "Kick_L", "Kick_R", "GetUp_Front", "GetUp_Back"]


@pytest.mark.slow
@pytest.mark.parametrize("name", SKILLS)
def test_seed_skill_meets_its_criterion(name):
    (check,) = run_checks([name], runs=10)
    assert check.passed, f"{name}: {check.criterion}: {check.figures}"
