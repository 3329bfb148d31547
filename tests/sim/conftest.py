import pytest

from skilldsl import lang  # noqa: F401  (skill.py needs the front end imported first)


@pytest.fixture(scope="session")
def sim():
    from skilldsl.sim import Simulator
    return Simulator(robot_type=0, noise=False)


@pytest.fixture(scope="session")
def noisy_sim():
    from skilldsl.sim import Simulator
    return Simulator(robot_type=0, noise=True)


@pytest.fixture(scope="session")
def library():
    from skilldsl.sim.load import library_skills
    return library_skills(0)
