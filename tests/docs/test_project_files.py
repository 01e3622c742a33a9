"""The project files that users look for agree with the one version in pyproject.toml."""

import tomllib
from pathlib import Path

import wetgranular

ROOT = Path(__file__).resolve().parents[2]


def test_version_in_one_place():
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert wetgranular.__version__ == version
    assert f"## [{version}]" in (ROOT / "CHANGELOG.md").read_text()
    # CITATION.cff cites without its own version field (the version lives in pyproject.toml)
    assert "\nversion:" not in (ROOT / "CITATION.cff").read_text()


def test_citation_cites_package_and_study():
    text = (ROOT / "CITATION.cff").read_text()
    assert text.startswith("cff-version: 1.2.0")
    assert "type: software" in text
    assert "Pattern formation in wet granular matter under vertical vibrations" in text
    assert "arXiv:1505.04079" in text


def test_readme_quick_start_is_two_commands():
    readme = (ROOT / "README.md").read_text()
    quick = readme.split("## Quick start", 1)[1].split("```bash", 1)[1].split("```", 1)[0]
    commands = [line for line in quick.strip().splitlines() if line.strip()]
    assert [c.split()[0:2] for c in commands] == [["make", "run"], ["make", "test"]]
    assert "make docs" in readme
    assert "docs/index.md" in readme
