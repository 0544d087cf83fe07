"""README.md stays a short page for users that cannot rot: its length, its two commands, the
repository paths it names, and its table of the tiller stage's QC flags against the code."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()
#: Folders a run or setup writes: paths under them need not exist in a checkout.
GENERATED = ("results/", "logs/", "benchmarks/", "resources/", ".venv/", ".snakemake/")


def repository_paths(text: str) -> list[str]:
    """Backticked tokens that name a path: they hold a slash, are not under a generated folder,
    and are not a placeholder pattern (`rules/<stage>.smk`, `results/{sample}`)."""
    return [
        t
        for t in re.findall(r"`([^`\s]+)`", text)
        if "/" in t
        and not t.startswith(GENERATED)
        and not re.search(r"[<>{}]", t)
        and "://" not in t
    ]


def test_readme_is_at_most_300_lines() -> None:
    assert len(README.splitlines()) <= 300


def test_readme_gives_make_run_and_make_test() -> None:
    assert "make run" in README and "make test" in README


def missing_paths(paths: list[str]) -> list[str]:
    return [p for p in paths if not (any(ROOT.glob(p)) if "*" in p else (ROOT / p).exists())]


def test_every_repository_path_in_readme_exists() -> None:
    paths = repository_paths(README)
    assert "config/README.md" in paths and "profiles/slurm/" in paths  # the filter keeps real paths
    assert not missing_paths(paths), "README.md names paths that do not exist"


@pytest.mark.parametrize("page", sorted(p.name for p in (ROOT / "docs" / "methods").glob("*.md")))
def test_every_repository_path_in_a_method_page_exists(page: str) -> None:
    text = (ROOT / "docs" / "methods" / page).read_text()
    assert not missing_paths(repository_paths(text)), f"docs/methods/{page} names missing paths"


def tiller_sources() -> str:
    return "\n".join(p.read_text() for p in sorted((ROOT / "cereal3d" / "tiller").glob("*.py")))


def flag_table() -> list[str]:
    """The first cell of each row of README's QC-flag table (between its heading and the next)."""
    section = README.split("## QC flags", 1)[1].split("\n## ", 1)[0]
    cells = re.findall(r"^\| ([^|]+) \|", section, flags=re.MULTILINE)
    return [name for cell in cells for name in re.findall(r"`([^`]+)`", cell)]


def test_every_flag_in_the_readme_is_emitted_by_the_tiller_code() -> None:
    code = tiller_sources()
    names = flag_table()
    assert len(names) > 20
    stems = [re.split(r"[:<]", name)[0].rstrip(": …") for name in names]
    assert not [s for s in stems if f'"{s}' not in code], "flags the tiller code never writes"


def test_every_flag_the_tiller_code_appends_is_in_the_readme() -> None:
    """Flags are appended to a list, or returned as a group's one-flag tuple (qc_flags)."""
    code = tiller_sources()
    appended = set(re.findall(r"(?:append|add)\(\s*\"([a-z0-9_]+)\"", code))
    returned = set(re.findall(r"\(\"([a-z0-9_]+)\",\)", code)) - {"flag_leaf", "leaf2", "leaf3"}
    assert {"slicing_unstable"} <= appended and {"leaf_not_found", "slicings_disagree"} <= returned
    assert not (appended | returned) - set(flag_table()) - {"wall_not_found", "colour_not_used"}
    assert "`wall_not_found`" in README and "`colour_not_used`" in README
