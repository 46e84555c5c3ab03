"""Key scripts (aliases, counts, errors with the line) and the README's key table, the kits' own."""

from __future__ import annotations

import pytest

from tests.conftest import ROOT
from workbench.experiment import by_name
from workbench.teleop.keys import KeyScriptError, markdown_table, parse_keys


def test_key_scripts_parse_with_aliases_counts_and_clear_errors(tmp_path):
    precision = by_name("precision").teleop()
    assert parse_keys("n\n] 2  # larger\n\n? \nright 3\n", precision) == \
        ["n", "right_square_bracket", "right_square_bracket", "question_mark", "right", "right", "right"]
    with pytest.raises(KeyScriptError, match=r"keys.txt:2: unknown key 'x' for the precision cell"):
        parse_keys("n\nx\n", precision, "keys.txt")
    with pytest.raises(KeyScriptError, match=r"keys.txt:1: expected `KEY \[COUNT\]`"):
        parse_keys("right -2\n", precision, "keys.txt")
    with pytest.raises(KeyScriptError, match="unknown key 'p'"):  # an image program is the modular cell's
        parse_keys("p\n", precision, "keys.txt")


def test_readme_key_table_is_the_kits_table():
    table = markdown_table([by_name("precision").teleop(), by_name("amp_hmm").teleop()])
    assert table in (ROOT / "README.md").read_text()
