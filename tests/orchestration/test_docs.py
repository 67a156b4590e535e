"""Generated documentation stays in step with the code it is generated from."""
import pytest

from cranefmi import contract
from orchestration import docs


def test_generated_blocks_are_up_to_date():
    assert docs.stale() == [], "run: python -m orchestration.docs"


def test_contract_table_has_one_row_per_signal_in_order():
    rows = docs.contract_table().splitlines()[2:]
    assert [r.split("|")[1].strip().strip("`") for r in rows] == [s.name for s in contract.SIGNALS]
    assert rows[5] == "| `u_x` | V | Real | controller | plant | required (controller, plant) |"
    assert rows[17] == "| `theta_x_est` | rad | Real | controller | planner | optional |"


def test_a_stale_block_is_found_and_rewritten(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("intro\n<!-- generated: contract -->\nold\n<!-- end: contract -->\nrest\n")
    assert docs.stale(tmp_path) == ["README.md: contract"]
    assert docs.write(tmp_path) == ["README.md"]
    text = readme.read_text()
    assert "old" not in text and text.startswith("intro\n<!-- generated: contract -->\n| signal |")
    assert text.endswith("<!-- end: contract -->\nrest\n") and docs.stale(tmp_path) == []


def test_a_file_without_the_block_is_an_error():
    with pytest.raises(ValueError, match="no generated block 'contract'"):
        docs.render("nothing here", "contract", "x")
