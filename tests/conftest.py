import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture
def write_toml(tmp_path):
    """Write a TOML text to a file and return its path."""
    def _write(text, name="case.toml"):
        path = tmp_path / name
        path.write_text(text)
        return path
    return _write
