"""softgrasp.eval / plan / sim / hold against the CLI's JSON on the examples, and bad documents
raising InputError with the CLI's field path and message."""

import copy
import json

import numpy as np
import pytest

import softgrasp
from conftest import cli_json, example, run_cli


def test_eval_matches_cli_on_examples():
    for name in ("apple_default.yaml", "sphere_two_fingers.json"):
        want = cli_json("eval", example(name), "--json")
        assert softgrasp.eval(example(name)) == want, name
    # the same document as a dict, and a criterion override
    doc = json.load(open(example("sphere_two_fingers.json")))
    assert softgrasp.eval(doc) == cli_json("eval", example("sphere_two_fingers.json"), "--json")
    assert softgrasp.eval(doc, criterion="l2") == cli_json("eval", example("sphere_two_fingers.json"), "--json",
                                                           "--criterion", "l2")


def test_eval_hand_checkable_sphere():
    # two opposed rigid tips on a 0.2 kg sphere, mu 0.5: each carries half the weight by friction,
    # so the least largest normal force is (m g / 2) / mu = 1.96133 N.
    ev = softgrasp.eval(json.load(open(example("sphere_two_fingers.json"))))
    assert ev["feasible"] is True
    assert ev["quality"] == pytest.approx(1.96133, rel=1e-7)
    np.testing.assert_allclose([c["normal_force_N"] for c in ev["loads"][0]["contacts"]], [1.96133] * 2, rtol=1e-7)


def without_wall_time(doc):
    """The document without its wall-clock `seconds` (the only field two runs may differ in)."""
    if isinstance(doc, dict):
        return {k: without_wall_time(v) for k, v in doc.items() if k != "seconds"}
    if isinstance(doc, list):
        return [without_wall_time(v) for v in doc]
    return doc


def test_plan_matches_cli(tmp_path):
    want = cli_json("plan", example("apple_plan.yaml"), "--json", "--starts", "1", "--quiet")
    got = softgrasp.plan(example("apple_plan.yaml"), starts=1)
    assert "seconds" in got and "seconds" in got["local_optima"][0]
    assert without_wall_time(got) == without_wall_time(want)
    # every method, on the pepper mesh too (a different surface kind through the same reader)
    want = cli_json("plan", example("plan_pepper_mesh.yaml"), "--json", "--method", "exhaustive", "--nodes", "200", "--quiet")
    got = softgrasp.plan(example("plan_pepper_mesh.yaml"), method="exhaustive", nodes=200)
    assert without_wall_time(got) == without_wall_time(want)
    # a plan document goes back into eval, as the CLI's --out file does
    (tmp_path / "plan.json").write_text(json.dumps(got))
    assert softgrasp.eval(got) == cli_json("eval", tmp_path / "plan.json", "--json")


def yaml_doc(name):
    """An example's YAML as a dict (Debian's python3-yaml, which make deps installs)."""
    import yaml
    with open(example(name)) as f:
        return yaml.safe_load(f)


def test_plan_of_a_dict_matches_cli_on_its_file():
    doc = yaml_doc("apple_plan.yaml")
    want = cli_json("plan", example("apple_plan.yaml"), "--json", "--starts", "1", "--quiet")
    assert without_wall_time(softgrasp.plan(doc, starts=1)) == without_wall_time(want)


@pytest.mark.parametrize("edit,field", [
    (lambda d: d.update(k=0), "k"),
    (lambda d: d["loads"][1].update(family="earthquake"), "loads[1].family"),
    (lambda d: d["constraints"].update(min_distance_m=-0.01), "constraints.min_distance_m"),
])
def test_bad_plan_documents_raise_with_the_field_path(tmp_path, edit, field):
    doc = yaml_doc("apple_plan.yaml")
    edit(doc)
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.plan(doc, starts=1)
    assert e.value.field == field
    assert str(e.value).startswith(field + ": ")
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(doc))
    _, _, err = run_cli("plan", f, "--json", "--starts", "1", expect=(2,))
    assert str(e.value) in err


def test_bad_scenario_raises_with_the_field_path(tmp_path):
    # the scenario's file with one value broken (as YAML text: its `on:` key is not a boolean
    # to softgrasp's reader, as it would be to PyYAML's)
    text = open(example("sim_proposal_llr.yaml")).read()
    assert "  mu: 1.0 " in text
    f = tmp_path / "bad.yaml"
    f.write_text(text.replace("  mu: 1.0 ", "  mu: -1.0 "))
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.sim(f, duration_s=0.01)
    assert e.value.field == "contact.mu"
    _, _, err = run_cli("sim", f, "--duration", "0.01", "--json", expect=(2,))
    assert str(e.value) in err


def test_plan_overrides_name_the_keyword():
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.plan(example("apple_plan.yaml"), method="newton")
    assert e.value.field == "method"
    _, _, err = run_cli("plan", example("apple_plan.yaml"), "--method", "newton", expect=(2,))
    assert str(e.value).split(": ", 1)[1] in err  # the CLI's message, with --method for method
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.plan(example("apple_plan.yaml"), starts=-2)
    assert e.value.field == "starts"


def bad_eval_doc(path, value):
    doc = json.load(open(example("sphere_two_fingers.json")))
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return doc


@pytest.mark.parametrize("path,value,field", [
    (("object", "mass_kg"), -1.0, "object.mass_kg"),
    (("object", "mu"), "high", "object.mu"),
    (("contacts", 1, "push_dir"), [0, 0], "contacts[1].push_dir"),
    (("loads", 0, "wrench"), [1, 2, 3], "loads[0].wrench"),
    (("criterion",), "linfinity", "criterion"),
])
def test_bad_documents_raise_with_the_field_path(tmp_path, path, value, field):
    doc = bad_eval_doc(path, value)
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.eval(doc)
    assert isinstance(e.value, ValueError)
    assert e.value.field == field
    assert str(e.value).startswith(field + ": ")
    # the CLI says the same about the same file, and exits 2
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(doc))
    _, _, err = run_cli("eval", f, "--json", expect=(2,))
    assert str(e.value) in err


def test_implausible_inputs_raise_unless_allowed_as_the_cli_does(tmp_path):
    # E_Pa: 2 (MPa written as Pa) is well-formed but no object's modulus (1 kPa - 100 GPa): the
    # CLI exits 2 naming the field; --allow-implausible warns and evaluates.
    doc = bad_eval_doc(("object", "material", "E_Pa"), 2.0)
    f = tmp_path / "implausible.json"
    f.write_text(json.dumps(doc))
    _, _, err = run_cli("eval", f, "--json", expect=(2,))
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.eval(doc)
    assert e.value.field == "object.material.E_Pa"
    # the CLI's sentence, with the Python way to go on
    assert str(e.value).replace("allow_implausible=True", "--allow-implausible") in err
    assert "did you mean 2e+06" in str(e.value)  # the likely slip is named
    with pytest.warns(softgrasp.ImplausibleWarning, match="object.material.E_Pa"):
        got = softgrasp.eval(doc, allow_implausible=True)
    assert got == cli_json("eval", f, "--json", "--allow-implausible")
    # a plausible document warns nothing
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error", softgrasp.ImplausibleWarning)
        softgrasp.eval(example("sphere_two_fingers.json"))


def test_an_implausible_plan_raises_unless_allowed():
    # semi-axes in millimetres under an _m key: a 60-80 m object
    import yaml
    doc = yaml.safe_load(open(example("apple_plan.yaml")))
    doc["object"] = {"superquadric": {"semi_axes_m": [40, 40, 38], "exponents": [1, 1]},
                     "material": {"E_Pa": 2.0e6, "nu": 0.385}, "mass_kg": 0.23, "mu": 0.36}
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.plan(doc, base_dir=example(""), starts=1)
    assert e.value.field.startswith("object")
    assert "semi_axes_m" in str(e.value)


def test_not_a_document():
    with pytest.raises(softgrasp.InputError):
        softgrasp.eval([1, 2, 3])
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.eval({"object": {"mass_kg": float("nan")}})
    assert "not JSON" in str(e.value)
    with pytest.raises(softgrasp.InputError) as e:
        softgrasp.eval("/nonexistent/grasp.yaml")
    assert "cannot read" in str(e.value)


def test_sim_matches_cli(tmp_path):
    want = cli_json("sim", example("sim_proposal_llr.yaml"), "--duration", "0.2", "--json", "--out", tmp_path)
    got = softgrasp.sim(example("sim_proposal_llr.yaml"), duration_s=0.2)
    series = got.pop("timeseries")
    assert got == want
    # the time series equals the CLI's CSV (written with 9 significant digits)
    rows = [line.split(",") for line in (tmp_path / "timeseries.csv").read_text().splitlines()]
    assert list(series) == rows[0] == want["columns"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (want["samples"], len(want["columns"]))
    for i, c in enumerate(rows[0]):
        np.testing.assert_allclose(series[c], data[:, i], rtol=1e-8, atol=1e-300, err_msg=c)
    assert series["t_s"][-1] == pytest.approx(0.2)


def test_hold_matches_cli(tmp_path):
    plan = softgrasp.plan(example("apple_plan.yaml"), starts=1)
    f = tmp_path / "plan.json"
    f.write_text(json.dumps(plan))
    assert softgrasp.hold(plan) == cli_json("sim", "--hold", f, "--json")


def test_hold_of_a_bad_plan_names_the_field(tmp_path):
    plan = softgrasp.plan(example("apple_plan.yaml"), starts=1)
    missing = copy.deepcopy(plan)
    del missing["contacts"]
    wrong = copy.deepcopy(plan)
    wrong["contacts"][1]["planned_normal_force_N"] = "x"
    for bad, field in ((missing, "contacts"), (wrong, "contacts[1].planned_normal_force_N")):
        with pytest.raises(softgrasp.InputError) as e:
            softgrasp.hold(bad)
        assert e.value.field == field
        assert str(e.value).startswith(field + ": ")
        # the CLI says the same about the same file, and exits 2
        f = tmp_path / "bad.json"
        f.write_text(json.dumps(bad))
        _, _, err = run_cli("sim", "--hold", f, "--json", expect=(2,))
        assert str(e.value) in err
