import shutil
from pathlib import Path

import pytest

FIXTURES = Path(__file__).parent / "fixtures"


@pytest.fixture
def agent_dir(tmp_path):
    """A folder with the fixture skills and parameter files; write agents into it."""
    for f in FIXTURES.iterdir():
        if f.is_file():
            shutil.copy(f, tmp_path / f.name)
    return tmp_path


@pytest.fixture
def write_agent(agent_dir):
    def write(text: str, name: str = "test.agent") -> Path:
        p = agent_dir / name
        p.write_text(text, encoding="utf-8")
        return p
    return write
