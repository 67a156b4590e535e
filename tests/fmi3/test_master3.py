"""What the master accepts of an FMI 3.0 model description."""
import zipfile

import pytest

from orchestration.cosim.errors import ConfigError
from orchestration.cosim.system import load_component

_DESCRIPTION = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Arrays" instantiationToken="{{0}}">
  <CoSimulation modelIdentifier="Arrays"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="1" causality="input" variability="continuous" start="0"/>
    <Int32 name="n" valueReference="2" causality="output" variability="discrete" initial="exact" start="0"/>
    {extra}
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2"/>
  </ModelStructure>
</fmiModelDescription>
"""


def _fmu(path, extra: str = ""):
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("modelDescription.xml", _DESCRIPTION.format(extra=extra))
    return path


def test_fmi3_types_read_as_the_fmi2_ones(tmp_path):
    info = load_component("arrays", _fmu(tmp_path / "Arrays.fmu"))
    assert {p.key: p.type for p in info.ports("input").values()} == {"u": "Real"}
    assert {p.key: p.type for p in info.ports("output").values()} == {"n": "Integer"}


def test_an_array_variable_is_refused_naming_it(tmp_path):
    array = ('<Float64 name="y" valueReference="3" causality="output" variability="continuous" '
             'initial="exact" start="0 0"><Dimension start="2"/></Float64>')
    with pytest.raises(ConfigError, match=r"arrays: .*Arrays\.fmu: y is an array \(Real\), which the master "
                                          r"does not support"):
        load_component("arrays", _fmu(tmp_path / "Arrays.fmu", array))
