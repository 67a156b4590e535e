"""Test doubles: plant FMUs that break the contract in one chosen way.

Each is built from a generated package with a name unique to it (pythonfmu FMUs share one
``sys.modules`` per process), reusing the real plant's variable table with rows dropped or
their unit changed.  Their doStep does nothing: they exist for start-up validation.
"""
import textwrap
from pathlib import Path

from orchestration.build.fmus import build_fmu
from orchestration.crane.fmus import FmuEntry

_TEMPLATE = '''
"""Test double of the crane plant: {doc}"""
from dataclasses import replace
from xml.etree.ElementTree import SubElement

from cranefmi.slave import TableSlave
from crane_plant_fmu.variables import VARIABLES as PLANT

DROP = {drop!r}
UNITS = {units!r}
VARIABLES = tuple(v for v in PLANT if v.name not in DROP)


class {cls}(TableSlave):
    VARIABLES = VARIABLES
    MODEL_NAME = {cls!r}
    DESCRIPTION = {doc!r}
    OUTPUT_VARIABILITY = "continuous"

    def initialize(self, params):
        pass

    def step(self, t, h):
        pass

    def to_xml(self, model_options=dict()):
        root = super().to_xml(model_options)
        for node in root.find("ModelVariables"):
            if node.get("name") in UNITS:
                node[0].set("unit", UNITS[node.get("name")])
        defs = root.find("UnitDefinitions")
        for unit in set(UNITS.values()):
            SubElement(SubElement(defs, "Unit", name=unit), "BaseUnit", kg="1", m="2", s="-3", A="-1",
                       factor="0.001")
        return root
'''


def build_fake_plant(tmp: Path, tag: str, drop=(), units=None, doc="a contract-breaking plant") -> Path:
    """Build ``FakePlant<tag>.fmu`` into ``tmp`` and return its path."""
    package = f"fake_plant_{tag}"
    cls = f"FakePlant{tag.capitalize()}"
    folder = Path(tmp) / "src" / package
    folder.mkdir(parents=True)
    (folder / "__init__.py").write_text("")
    (folder / "slave.py").write_text(textwrap.dedent(_TEMPLATE.format(
        doc=doc, drop=set(drop), units=dict(units or {}), cls=cls)))
    recipe = FmuEntry(cls, str(folder), f"{package}.slave:{cls}", extra=("crane_plant_fmu",))
    return build_fmu(recipe, Path(tmp))
