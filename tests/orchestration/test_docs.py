"""Generated documentation stays in step with the code it is generated from, and the equation
map of ``docs/equations.md`` names every equation of the paper and only code that exists."""
import json
import re
from pathlib import Path

import pytest

from cranefmi import contract
from orchestration.build import docs

ROOT = docs.ROOT
EQUATIONS = ROOT / "docs" / "equations.md"
#: the paper's numbered equations that the map must cover
PAPER_EQUATIONS = range(1, 44)

_ROW = re.compile(r"^\|\s*\((\d+)\)\s*\|")
_REFERENCE = re.compile(r"`([A-Za-z0-9_./-]+\.py):([A-Za-z_][A-Za-z0-9_.]*)`")
_NOT_IMPLEMENTED = "—"


# -- generated blocks ----------------------------------------------------------------------------
def test_generated_blocks_are_up_to_date():
    assert docs.stale() == [], "run: python -m orchestration.build.docs"


def test_every_block_is_in_its_file_once():
    for block in docs.BLOCKS:
        text = (ROOT / block.file).read_text()
        assert text.count(f"<!-- generated: {block.name} -->") == 1, block
        assert text.count(f"<!-- end: {block.name} -->") == 1, block


def test_each_fmu_page_carries_its_variable_table():
    pages = {(b.file, b.name) for b in docs.BLOCKS}
    for page in ("plant", "controller", "planner", "shaper-planner", "lqr-controller"):
        assert (f"docs/{page}.md", f"{page}-variables") in pages
    assert ("docs/contract.md", "contract") in pages and ("docs/results.md", "results") in pages
    # the README is the front door: the contract table lives in the docs only
    assert not any(b.file == "README.md" for b in docs.BLOCKS)


def test_contract_table_has_one_row_per_signal_in_order():
    rows = docs.contract_table().splitlines()[2:]
    assert [r.split("|")[1].strip().strip("`") for r in rows] == [s.name for s in contract.SIGNALS]
    assert rows[5] == "| `u_x` | V | Real | controller | plant | required (controller, plant) |"
    assert rows[17] == "| `theta_x_est` | rad | Real | controller | planner | optional |"


def test_roles_table_lists_what_each_role_declares():
    rows = [r.split(" | ") for r in docs.roles_table().splitlines()[2:]]
    for role in contract.ROLES:
        mine = [r for r in rows if r[0] == f"| {role}"]
        assert [r[2].strip("`") for r in mine] == [s.name for s in contract.for_role(role)
                                                   if s.causality_for(role) == "output"] + \
            [s.name for s in contract.for_role(role) if s.causality_for(role) == "input"]
        required = {r[2].strip("`") for r in mine if r[3] == "required"}
        assert required == {s.name for s in contract.required(role)}


@pytest.mark.parametrize("package, block", [("crane_plant_fmu", "plant-variables"),
                                            ("controller_fmu", "controller-variables"),
                                            ("planner_fmu", "planner-variables"),
                                            ("shaper_planner_fmu", "shaper-planner-variables"),
                                            ("lqr_controller_fmu", "lqr-controller-variables")])
def test_variable_table_has_one_row_per_variable_in_order(package, block):
    import importlib

    table = importlib.import_module(f"{package}.variables").VARIABLES
    rows = next(b.make for b in docs.BLOCKS if b.name == block)().splitlines()
    assert rows[0] == "| name | causality | type | unit | start | range | description |"
    assert [r.split(" | ")[0].removeprefix("| ").strip("`") for r in rows[2:]] == [v.name for v in table]
    for row, v in zip(rows[2:], table):
        # a row has exactly 7 cells: no unescaped pipe in a description breaks the table
        assert len(re.split(r"(?<!\\)\|", row)) == 9, row
        assert f"| {v.causality} | {v.type} | {v.unit or '-'} |" in row


def _rows_by_name(table) -> dict[str, str]:
    return {r.split(" | ")[0].removeprefix("| ").strip("`"): r for r in docs.variable_table(table).splitlines()}


def test_variable_rows_show_start_and_range():
    from crane_plant_fmu.variables import VARIABLES as PLANT
    from planner_fmu.variables import VARIABLES as PLANNER

    by_name = _rows_by_name(PLANT)
    assert by_name["m"].startswith("| `m` | parameter | Real | kg | 0.8 | (0, inf) | load mass")
    assert "| `theta_x0` | parameter | Real | rad | 0 | (-pi/2, pi/2) |" in by_name["theta_x0"]
    assert "| Integer | - | 4096 | [1, inf) |" in by_name["encoder_ppr"]
    assert "| Boolean | - | true | - |" in by_name["friction"]
    assert "| [1e-06, 0.1] |" in by_name["max_substep"]
    planner = _rows_by_name(PLANNER)
    assert "1.5\\*\\|l_dot\\|max" in planner["k_theta_x"]     # pipes and asterisks escaped


def test_a_stale_block_is_found_and_rewritten(tmp_path):
    (tmp_path / "docs").mkdir()
    page = tmp_path / "docs" / "lqr-controller.md"
    page.write_text("intro\n<!-- generated: lqr-controller-variables -->\nold\n"
                    "<!-- end: lqr-controller-variables -->\nrest\n")
    blocks = [b for b in docs.BLOCKS if b.file == "docs/lqr-controller.md"]
    assert docs.stale(tmp_path, blocks) == ["docs/lqr-controller.md: lqr-controller-variables"]
    assert docs.write(tmp_path, blocks) == ["docs/lqr-controller.md"]
    text = page.read_text()
    assert "old" not in text and text.startswith("intro\n<!-- generated: lqr-controller-variables -->\n| name |")
    assert text.endswith("<!-- end: lqr-controller-variables -->\nrest\n") and docs.stale(tmp_path, blocks) == []


def test_two_blocks_of_one_file_are_both_rewritten(tmp_path):
    (tmp_path / "docs").mkdir()
    page = tmp_path / "docs" / "contract.md"
    page.write_text("<!-- generated: contract -->\nx\n<!-- end: contract -->\nmiddle\n"
                    "<!-- generated: roles -->\ny\n<!-- end: roles -->\n")
    blocks = [b for b in docs.BLOCKS if b.file == "docs/contract.md"]
    assert docs.stale(tmp_path, blocks) == ["docs/contract.md: contract", "docs/contract.md: roles"]
    assert docs.write(tmp_path, blocks) == ["docs/contract.md"]
    text = page.read_text()
    assert "\nx\n" not in text and "\ny\n" not in text and "\nmiddle\n" in text
    assert docs.stale(tmp_path, blocks) == []


def test_a_file_without_the_block_is_an_error():
    with pytest.raises(ValueError, match="no generated block 'contract'"):
        docs.render("nothing here", "contract", "x")


def test_check_exits_1_on_a_stale_block(monkeypatch, capsys):
    monkeypatch.setattr(docs, "stale", lambda: ["docs/contract.md: contract"])
    assert docs.main(["--check"]) == 1
    assert "out of date: docs/contract.md: contract" in capsys.readouterr().err


# -- the results tables ---------------------------------------------------------------------------
def _golden_copy(tmp_path: Path) -> Path:
    """A copy of tests/golden to edit: the tables must come from these files, not from elsewhere."""
    folder = tmp_path / "golden"
    folder.mkdir()
    for case in (*docs.PAPER_CASES, "fast-III-jacobi"):
        (folder / f"{case}.json").write_text((docs.GOLDEN / f"{case}.json").read_text())
    return folder


def test_results_table_has_the_six_cases_from_their_golden_metrics():
    rows = [r.split(" | ") for r in docs.results_table().splitlines()[2:]]
    assert [r[0].removeprefix("| ") for r in rows] == ["slow-I", "slow-II", "slow-III", "fast-I", "fast-II", "fast-III"]
    for row, case in zip(rows, docs.PAPER_CASES):
        m = json.loads((docs.GOLDEN / f"{case}.json").read_text())["metrics"]
        assert row[1] == f"{m['peak_swing_deg']:.2f}"
        assert row[3] == f"{m['max_end_of_transition_error_mm']:.3f}"
        assert row[5] == f"{max(m['max_abs_u_V'].values()):.1f}"
        assert row[7] == f"{m['replan_count']} |"


def test_results_tables_follow_the_golden_files(tmp_path):
    golden = _golden_copy(tmp_path)
    assert docs.results_table(golden) == docs.results_table()
    data = json.loads((golden / "fast-III-jacobi.json").read_text())
    data["metrics"]["rms_tracking_error_moving_mm"]["x"] = 12.345
    data["metrics"]["peak_swing_deg"] = 7.0
    (golden / "fast-III-jacobi.json").write_text(json.dumps(data))
    rows = docs.coupling_table(golden).splitlines()
    assert rows[2].startswith("| Gauss–Seidel | ") and rows[3].startswith("| Jacobi | 7.00 | ")
    assert "| 12.35 / " in rows[3] and docs.coupling_table(golden) != docs.coupling_table()
    assert docs.results_table(golden) == docs.results_table()      # the Jacobi run is not a paper case


def test_the_hosts_table_follows_the_bench_file(tmp_path):
    bench = {"hosts": [{"host": "h1", "version": "1.2", "fmi": "2.0", "coupling": "jacobi", "agreement": 0.0,
                        "run_time_s": 4.96},
                       {"host": "h2", "version": "0.3", "fmi": "2.0", "coupling": "gauss-seidel",
                        "agreement": 4.5e-13, "run_time_s": 120.0},
                       {"host": "h3", "reason": "needs a compiler"}],
             "ours_run_time_s": {"jacobi": 1.61}, "machine": "a machine"}
    measured = tmp_path / "hosts.json"
    measured.write_text(json.dumps(bench))
    rows = docs.hosts_table(measured).splitlines()
    assert rows[2] == "| h1 | 1.2 | 2.0 | Jacobi | 0 | 5.0 |"
    assert rows[3] == "| h2 | 0.3 | 2.0 | Gauss–Seidel | 4.5e-13 | 120.0 |"
    assert rows[4] == "| h3 | – | – | – | not run: needs a compiler | – |"
    assert rows[-1] == "Our master on the same loop: 1.6 s (Jacobi). Measured on a machine."


# -- the equation map -----------------------------------------------------------------------------
def equation_rows(text: str) -> dict[int, list[list[str]]]:
    """``{n: [cells of each row of equation (n)]}`` of the tables of ``text``."""
    rows: dict[int, list[list[str]]] = {}
    for line in text.splitlines():
        m = _ROW.match(line)
        if m:
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
            rows.setdefault(int(m.group(1)), []).append(cells)
    return rows


def _defines(source: str, name: str) -> bool:
    return re.search(rf"^\s*(?:async\s+)?(?:def|class)\s+{re.escape(name)}\b", source, re.M) is not None


def reference_problems(text: str, root: Path) -> list[str]:
    """Every ``file:function`` of ``text`` that does not exist under ``root``.

    The file must exist, and every part of a dotted name (``Class.method``) must be defined in
    it as ``def part`` or ``class part``.
    """
    problems = []
    for file, dotted in sorted(set(_REFERENCE.findall(text))):
        path = root / file
        if not path.is_file():
            problems.append(f"{file}:{dotted}: no file {file}")
            continue
        source = path.read_text()
        missing = [part for part in dotted.split(".") if not _defines(source, part)]
        if missing:
            problems.append(f"{file}:{dotted}: {file} defines no {', '.join(missing)}")
    return problems


def coverage_problems(text: str) -> list[str]:
    """Equations 1-43 without exactly one row, and rows with neither code nor a reason."""
    rows = equation_rows(text)
    problems = [f"equation ({n}) has no row" for n in PAPER_EQUATIONS if n not in rows]
    problems += [f"equation ({n}) has {len(r)} rows" for n, r in rows.items() if len(r) > 1]
    for n, found in rows.items():
        for cells in found:
            if len(cells) != 4:
                problems.append(f"equation ({n}): {len(cells)} cells, not | (n) | what | where | note |")
                continue
            _, what, where, note = cells
            if not what:
                problems.append(f"equation ({n}) does not say what it is")
            if where == _NOT_IMPLEMENTED:
                if not note:
                    problems.append(f"equation ({n}) is not implemented and the note does not say why")
            elif not _REFERENCE.search(where):
                problems.append(f"equation ({n}): where {where!r} names no file:function "
                                f"(or {_NOT_IMPLEMENTED} with a reason)")
    return problems


def test_every_equation_of_the_paper_has_one_row():
    assert coverage_problems(EQUATIONS.read_text()) == []


def test_every_file_and_function_named_exists():
    text = EQUATIONS.read_text()
    assert len(set(_REFERENCE.findall(text))) > 30
    assert reference_problems(text, ROOT) == []


def test_the_checks_fail_on_a_missing_equation_and_a_wrong_name(tmp_path):
    text = EQUATIONS.read_text()
    without_7 = "\n".join(line for line in text.splitlines() if not line.startswith("| (7) |"))
    assert coverage_problems(without_7) == ["equation (7) has no row"]
    no_reason = text.replace("| (33) | storage function $V_\\theta$ | — | part of the stability proof; "
                             "not needed at run time |", "| (33) | storage function $V_\\theta$ | — |  |")
    assert no_reason != text and coverage_problems(no_reason) == [
        "equation (33) is not implemented and the note does not say why"]
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "m.py").write_text("class Model:\n    def step(self):\n        pass\n\n\n"
                                           "def f():\n    pass\n")
    table = ("| (1) | x | `pkg/m.py:Model.step`, `pkg/m.py:f` | |\n"
             "| (2) | y | `pkg/m.py:Model.solve`, `pkg/gone.py:f`, `pkg/m.py:g` | |\n")
    assert reference_problems(table, tmp_path) == [
        "pkg/gone.py:f: no file pkg/gone.py",
        "pkg/m.py:Model.solve: pkg/m.py defines no solve",
        "pkg/m.py:g: pkg/m.py defines no g",
    ]
