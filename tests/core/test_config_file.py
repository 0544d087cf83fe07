"""A config file's YAML slip (a tab, a Python tag) is named with its line before Snakemake loads it."""

from __future__ import annotations

from pathlib import Path

import pytest

from cereal3d.config_file import check_config_yaml
from cereal3d.errors import InputError


def test_a_tab_in_the_indentation_names_its_line(tmp_path: Path) -> None:
    path = tmp_path / "config.yaml"
    path.write_text("demo:\n  enabled: true\n\tseed: 3\n")
    with pytest.raises(InputError, match=rf"{path} line 3, column 1: indented with a tab"):
        check_config_yaml(path)


def test_a_python_tag_is_refused_before_it_can_run(tmp_path: Path) -> None:
    path = tmp_path / "config.yaml"
    marker = tmp_path / "ran"
    path.write_text(f"demo:\n  seed: !!python/object/apply:os.system ['touch {marker}']\n")
    with pytest.raises(InputError, match=rf"{path} line 2, column 9: could not determine a "
                                         "constructor for the tag .*plain values only"):
        check_config_yaml(path)
    assert not marker.exists()


def test_plain_yaml_passes(tmp_path: Path) -> None:
    path = tmp_path / "config.yaml"
    path.write_text("demo:\n  seed: 3\n  names: [a, b]\n")
    check_config_yaml(path)


def test_a_json_config_with_tabs_passes_as_snakemake_reads_it_as_json(tmp_path: Path) -> None:
    path = tmp_path / "config.json"
    path.write_text('{\n\t"demo": {"seed": 3}\n}\n')
    check_config_yaml(path)
