"""The OSP Interface Specification's files written by `cargo xtask fmu` and `cargo xtask ssp`:

* `<modelName>_OspModelDescription.xml` of the three models, valid against OspModelDescription
  1.0.1 (`tests/osp/OspModelDescription-1.0.1.xsd` with its `fmi2Unit.xsd`, from the Open
  Simulation Platform's osp-validator repository, osp-model-description/src/main/resources/, commit
  31bc9d73815eaa98e6ca8519dd401b2ae1783d1c); every variable a group names exists in the FMU's FMI 2
  modelDescription with the unit the group gives, every unit used is defined in UnitDefinitions with
  the modelDescription's SI exponents and factor, the variables of a leaf group share one causality,
  and the groups the OSP users connect are there (base: LinearAcceleration and AngularAcceleration
  in, Force and Torque out; load; struts; the Foundation's hull, equipment and deck);
* `OspSystemStructure.xml`, valid against `tests/osp/OspSystemStructure.xsd` (the same repository,
  osp-system-structure/src/main/resources/), its group connections between groups of equal size,
  output to input.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest
from lxml import etree

from conftest import fmu_dir

OSP = Path(__file__).resolve().parent / "osp"
NS = {"osp": "https://open-simulation-platform.com/OspModelDescription/1.0.1"}
SYSTEM_NS = {"s": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
MODELS = ("StewartBumper", "ShockPulse", "Foundation")


def _ensure() -> None:
    import test_ssp  # the session's `cargo xtask ssp` (builds the FMUs first when missing)

    test_ssp.ssp_path()


def _md(model: str) -> etree._ElementTree:
    with zipfile.ZipFile(fmu_dir() / f"{model}-fmi2.fmu") as z:
        return etree.fromstring(z.read("modelDescription.xml"))


def _osp(model: str) -> etree._ElementTree:
    _ensure()
    return etree.parse(str(fmu_dir() / f"{model}_OspModelDescription.xml"))


def _leaf_groups(element):
    """(element tag, name, [Variable elements]) of every group with variables, depth first."""
    for child in element:
        if not isinstance(child.tag, str) or child.tag.endswith("Variable"):
            continue
        variables = child.findall("osp:Variable", NS)
        if variables:
            yield etree.QName(child).localname, child.get("name"), variables
        yield from _leaf_groups(child)


@pytest.mark.parametrize("model", MODELS)
def test_osp_model_description_is_valid(model):
    schema = etree.XMLSchema(etree.parse(str(OSP / "OspModelDescription-1.0.1.xsd")))
    doc = _osp(model)
    assert schema.validate(doc), schema.error_log


@pytest.mark.parametrize("model", MODELS)
def test_osp_groups_name_the_fmu_variables_and_units(model):
    doc = _osp(model)
    md = _md(model)
    variables = {v.get("name"): v for v in md.iter("ScalarVariable")}
    md_units = {u.get("name"): u for u in md.iter("Unit")}
    defined = {u.get("name"): u for u in doc.getroot().iterfind("osp:UnitDefinitions/osp:Unit", NS)}
    used = set()
    names = []
    for kind, name, group in _leaf_groups(doc.getroot().find("osp:VariableGroups", NS)):
        names.append(name)
        causalities = set()
        for v in group:
            ref = v.get("ref")
            assert ref in variables, f"{model} group {name}: no variable {ref}"
            real = variables[ref].find("Real")
            assert real is not None and real.get("unit") == v.get("unit"), f"{ref}: unit"
            used.add(v.get("unit"))
            causalities.add(variables[ref].get("causality"))
        assert len(causalities) == 1, f"{model} group {name} mixes causalities {causalities}"
    assert len(names) == len(set(names)), f"{model}: group names repeat"
    assert used <= set(defined), f"{model}: units used but not defined: {used - set(defined)}"
    for name, unit in defined.items():
        theirs, ours = md_units[name].find("BaseUnit"), unit.find("osp:BaseUnit", NS)
        for key in ("kg", "m", "s", "rad", "factor"):
            default = "1" if key == "factor" else "0"
            assert float(ours.get(key, default)) == float(theirs.get(key, default)), f"{name} {key}"


def _groups(model):
    doc = _osp(model)
    return {name: (kind, [v.get("ref") for v in vs]) for kind, name, vs in
            _leaf_groups(doc.getroot().find("osp:VariableGroups", NS))}


def test_bumper_groups_are_those_osp_users_connect():
    groups = _groups("StewartBumper")
    md = {v.get("name"): v.get("causality") for v in _md("StewartBumper").iter("ScalarVariable")}
    expected = {
        "base.a": ("LinearAcceleration", "input"),
        "base.alpha": ("AngularAcceleration", "input"),
        "base.F": ("Force", "output"),
        "base.M": ("Torque", "output"),
        "load.a": ("LinearAcceleration", "output"),
        "load.alpha": ("AngularAcceleration", "output"),
    }
    for name, (kind, causality) in expected.items():
        assert groups[name][0] == kind
        assert {md[v] for v in groups[name][1]} == {causality}, name
    assert groups["base.F"][1] == ["base.F.x", "base.F.y", "base.F.z"]
    assert groups["strut.force"][1] == [f"strut[{i}].force" for i in range(1, 7)]
    if any(name.startswith("imu.") for name in md):
        assert groups["imu.f"][0] == "LinearAcceleration"
        assert groups["imu.omega"][0] == "AngularVelocity"


def test_foundation_groups():
    groups = _groups("Foundation")
    assert groups["hull.a"] == ("LinearAcceleration", ["hull.a.x", "hull.a.y", "hull.a.z"])
    assert groups["equipment.F"] == ("Force", ["equipment.F.x", "equipment.F.y", "equipment.F.z"])
    assert groups["deck.a"] == ("LinearAcceleration", ["deck.a.x", "deck.a.y", "deck.a.z"])


def test_osp_system_structure_is_valid_and_connects_output_to_input():
    _ensure()
    path = fmu_dir() / "OspSystemStructure.xml"
    schema = etree.XMLSchema(etree.parse(str(OSP / "OspSystemStructure.xsd")))
    doc = etree.parse(str(path))
    assert schema.validate(doc), schema.error_log
    sources = {s.get("name"): s.get("source") for s in doc.iterfind(".//s:Simulator", SYSTEM_NS)}
    assert set(sources) == {"shock", "deck", "bumper"}
    model_of = {name: source.split("-")[0] for name, source in sources.items()}
    pairs = []
    for connection in doc.iterfind(".//s:VariableGroupConnection", SYSTEM_NS):
        (a, b) = connection.findall("s:VariableGroup", SYSTEM_NS)
        ga = _groups(model_of[a.get("simulator")])[a.get("name")]
        gb = _groups(model_of[b.get("simulator")])[b.get("name")]
        assert ga[0] == gb[0] and len(ga[1]) == len(gb[1])
        ca = {v.get("name"): v.get("causality") for v in _md(model_of[a.get("simulator")]).iter("ScalarVariable")}
        cb = {v.get("name"): v.get("causality") for v in _md(model_of[b.get("simulator")]).iter("ScalarVariable")}
        assert {ca[v] for v in ga[1]} == {"output"} and {cb[v] for v in gb[1]} == {"input"}
        pairs.append((f"{a.get('simulator')}.{a.get('name')}", f"{b.get('simulator')}.{b.get('name')}"))
    assert pairs == [("shock.a", "deck.hull.a"), ("deck.deck.a", "bumper.base.a"),
                     ("bumper.base.F", "deck.equipment.F")]


def test_coupled_ssp_is_valid_and_is_the_same_system():
    """BumperOnDeck.ssp (the system for fmpy's SSP master) validates against the SSP 1.0 schema that
    fmpy ships, and its connections are the variables of OspSystemStructure.xml's group connections."""
    from fmpy.ssp.ssd import validate_tree

    _ensure()
    with zipfile.ZipFile(fmu_dir() / "BumperOnDeck.ssp") as archive:
        ssd = etree.fromstring(archive.read("SystemStructure.ssd"))
        assert {n for n in archive.namelist() if n.endswith(".fmu")} == {
            f"resources/{m}-fmi2.fmu" for m in ("ShockPulse", "Foundation", "StewartBumper")}
    validate_tree(ssd, "SystemStructureDescription.xsd")
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}
    connections = [(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
                   for c in ssd.iterfind(".//ssd:Connection", ns)]
    expected = []
    for (a, ga), (b, gb) in (("shock", "a"), ("deck", "hull.a")), (("deck", "deck.a"), ("bumper", "base.a")), \
            (("bumper", "base.F"), ("deck", "equipment.F")):
        model = {"shock": "ShockPulse", "deck": "Foundation", "bumper": "StewartBumper"}
        va, vb = _groups(model[a])[ga][1], _groups(model[b])[gb][1]
        expected += [(a, x, b, y) for x, y in zip(va, vb)]
    assert connections == expected
