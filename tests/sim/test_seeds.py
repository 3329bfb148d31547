"""The seed skills meet the issue's criteria over 10 seeded noisy runs (slow: pytest -m slow).
The same figures: skilldsl seedcheck (docs/skills.md)."""

import pytest

from skilldsl.tasks.seeds import run_checks

SKILLS = ["Stand", "WalkFront_S", "WalkBack_S", "Side_L", "Side_R", "Turn_L", "Turn_R",
          "Kick_L", "Kick_R", "GetUp_Front", "GetUp_Back"]


@pytest.mark.slow
@pytest.mark.parametrize("name", SKILLS)
def test_seed_skill_meets_its_criterion(name):
    (check,) = run_checks([name], runs=10)
    assert check.passed, f"{name}: {check.criterion}: {check.figures}"
