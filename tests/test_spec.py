"""Spec and suite loading: every kind of bad input gets its own one-line sentence."""

from __future__ import annotations

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from nrc_cli.errors import SpecError
from nrc_cli.spec import ExperimentSpec, load, parse_set, parse_yaml, validate_spec

GOOD = """
name: demo
seed: 3
plant: {kind: arm3, sensor: {kind: stereo}}
method: {kind: analytic-ik, branch: elbow-up}
expect:
  pos_err_max_mm: {lt: 0.001}
"""


def problems(path, *sets) -> list[str]:
    with pytest.raises(SpecError) as info:
        load(path, sets)
    return info.value.problems


def test_good_spec_loads_with_defaults(write):
    [(_, spec)] = load(write(GOOD))
    assert spec.name == "demo" and spec.plant.kind == "arm3" and spec.plant.sensor.kind == "stereo"
    assert spec.plant.l2 == 0.5 and spec.evaluate.n_targets == 1000
    assert spec.expect["pos_err_max_mm"].items() == [("lt", 0.001)]


def test_name_defaults_to_the_file_stem(write):
    [(_, spec)] = load(write("plant: {kind: arm3}\n", name="my-exp.yaml"))
    assert spec.name == "my-exp" and spec.method.kind == "analytic-ik"


def test_missing_file(tmp_path):
    assert problems(tmp_path / "nope.yaml") == [f"{tmp_path / 'nope.yaml'}: no such file"]


def test_yaml_syntax_error_has_line_and_column(write):
    path = write("name: x\nplant: {kind: arm3\nmethod: 1\n")
    [line] = problems(path)
    assert line.startswith(f"{path}:3:") and "YAML syntax error" in line


def test_empty_file(write):
    assert "empty" in problems(write("# nothing\n"))[0]


def test_top_level_must_be_a_mapping(write):
    assert "expected a mapping" in problems(write("- a\n- b\n"))[0]


def test_unknown_key_suggests_the_right_one(write):
    [line] = problems(write("plant: {kind: arm3, l22: 0.4}\n"))
    assert line.endswith(
        "plant.l22: unknown key 'l22' (did you mean 'l2'?); valid: kind, l1, l2, l3, lower, sensor, upper, workspace"
    )


def test_unknown_top_level_key(write):
    [line] = problems(write("methd: {kind: dls-ik}\n"))
    assert "methd: unknown key 'methd' (did you mean 'method'?)" in line


def test_unknown_kind_suggests_the_right_one(write):
    [line] = problems(write("method: {kind: analytc-ik}\n"))
    assert (
        "method: unknown kind 'analytc-ik' (did you mean 'analytic-ik'?); valid: alvinn, analytic-ik, computed-torque"
        in line
    )


def test_missing_kind_lists_the_kinds(write):
    [line] = problems(write("plant: {l1: 0.3}\n"))
    assert "plant: missing 'kind'; one of: planar-arm, arm3" in line


def test_value_out_of_range_names_bound_and_value(write):
    [line] = problems(write("plant: {kind: arm3, l2: -1}\n"))
    assert "plant.l2: must be > 0, got -1 (upper-arm length, m)" in line  # the bound, and what the setting is
    [line] = problems(write("method: {kind: dls-ik, max_iter: 0}\n"))
    assert "method.max_iter: must be >= 1, got 0 (" in line


def test_bad_literal_suggests(write):
    [line] = problems(write("method: {kind: analytic-ik, branch: elbow-upp}\n"))
    assert "method.branch: must be one of" in line and "(did you mean 'elbow-up'?)" in line


def test_wrong_type(write):
    [line] = problems(write("plant: {kind: arm3, l2: long}\n"))
    assert "plant.l2:" in line and "'long'" in line


def test_method_plant_pair_is_checked(write):
    [line] = problems(write("plant: {kind: planar-arm, lengths: [0.4, 0.3, 0.2]}\nmethod: {kind: analytic-ik}\n"))
    assert "plant: analytic-ik needs closed-form inverse kinematics" in line and "use dls-ik" in line


def test_unknown_claim_metric(write):
    [line] = problems(write("expect: {pos_err_man_mm: {lt: 1}}\n"))
    assert "expect.pos_err_man_mm: analytic-ik reports no metric 'pos_err_man_mm' (did you mean 'pos_err_m" in line


def test_claim_needs_an_operator(write):
    [line] = problems(write("expect: {pos_err_max_mm: {}}\n"))
    assert "expect.pos_err_max_mm: a claim needs at least one of lt, le, gt, ge" in line


def test_several_problems_are_all_reported(write):
    lines = problems(write("plant: {kind: arm3, l2: -1, l3: 0}\nseed: -4\n"))
    assert len(lines) == 3


def test_duplicate_key_is_an_error(write):
    [line] = problems(write("name: a\nname: b\n"))
    assert line.endswith(":2:1: duplicate key 'name'")  # where, and what (it is valid YAML syntax)


def test_workspace_and_limits_are_cross_checked(write):
    [line] = problems(write("plant: {kind: arm3, workspace: {kind: box, lo: [0, 0], hi: [1, 1, 1]}}\n"))
    assert "workspace.lo needs 3 values" in line
    [line] = problems(write("plant: {kind: arm3, lower: [0, 0, 0], upper: [1, 1, -1]}\n"))
    assert "every lower joint limit must be below its upper limit" in line


def test_set_overrides_and_revalidates(write):
    path = write(GOOD)
    [(_, spec)] = load(path, ["method.branch=elbow-down", "plant.sensor.noise_px=0.5", "evaluate.n_targets=7"])
    assert spec.method.branch == "elbow-down" and spec.plant.sensor.noise_px == 0.5 and spec.evaluate.n_targets == 7
    [(_, spec)] = load(path, ["plant.kind=planar-arm", "plant.sensor={kind: direct}"])
    assert spec.plant.kind == "planar-arm"
    assert "plant.l2: must be > 0" in problems(path, "plant.l2=-3")[0]
    assert "expected KEY.PATH=VALUE" in problems(path, "plant.l2")[0]
    assert parse_set("a.b=[1, 2]") == ("a.b", [1, 2])


def test_set_into_a_list_by_index(write):
    path = write("plant: {kind: planar-arm, lengths: [0.5, 0.5]}\n")
    [(_, spec)] = load(path, ["plant.lengths.1=0.3"])
    assert spec.plant.lengths == [0.5, 0.3]
    assert "is not an index" in problems(path, "plant.lengths.5=0.3")[0]


def test_suite_with_refs_overrides_and_inline_entries(write):
    write("plant: {kind: arm3}\nmethod: {kind: dls-ik}\n", name="configs/base.yaml")
    suite = write(
        "suite: s\nexperiments:\n"
        "  - config: configs/base.yaml\n"
        "  - config: configs/base.yaml\n    name: base-tight\n    set: {method.tol_mm: 0.0001}\n"
        "  - name: inline\n    plant: {kind: planar-arm}\n",
        name="experiments.yaml",
    )
    specs = [s for _, s in load(suite)]
    assert [s.name for s in specs] == ["base", "base-tight", "inline"]
    assert specs[1].method.tol_mm == 0.0001 and specs[0].method.tol_mm == 1e-3


def test_suite_problems_name_the_entry_and_file(write):
    write("plant: {kind: arm3, l9: 1}\n", name="configs/bad.yaml")
    suite = write(
        "experiments:\n  - config: configs/bad.yaml\n  - config: configs/missing.yaml\n  - 3\n"
        "  - {config: configs/bad.yaml, colour: red}\n",
        name="experiments.yaml",
    )
    lines = problems(suite)
    assert any("bad.yaml: plant.l9: unknown key 'l9'" in p for p in lines)
    assert any("missing.yaml: no such file" in p for p in lines)
    assert any("experiments[2]: expected a mapping" in p for p in lines)
    assert any("experiments[3]: colour: unknown key 'colour'" in p for p in lines)


def test_suite_names_must_be_distinct(write):
    suite = write("experiments:\n  - {name: a}\n  - {name: a}\n", name="s.yaml")
    assert "used more than once" in problems(suite)[0]


def test_every_field_is_documented_and_defaulted():
    """The API contract of DESIGN.md: descriptions everywhere, defaults for all but kind."""
    from pydantic import BaseModel

    from nrc_cli.methods import METHODS
    from nrc_cli.plants import PLANTS
    from nrc_cli.plants.arms.configs import BoxConfig, JointBoxConfig
    from nrc_cli.sensors.camera import CameraConfig, DirectSensorConfig, StereoConfig
    from nrc_cli.spec import Bound, Budget, Evaluate, Suite, SuiteRef

    models: list[type[BaseModel]] = [
        ExperimentSpec,
        Budget,
        Evaluate,
        Bound,
        Suite,
        CameraConfig,
        StereoConfig,
        DirectSensorConfig,
        JointBoxConfig,
        BoxConfig,
    ]
    models += list(PLANTS) + [m.config_model for m in METHODS]
    for model in models:
        assert model.model_config.get("extra") == "forbid", model
        for name, field in model.model_fields.items():
            if name == "kind":
                assert field.is_required(), f"{model.__name__}.kind must be required (the discriminator)"
                continue
            assert field.description, f"{model.__name__}.{name} has no description"
            assert not field.is_required(), f"{model.__name__}.{name} has no default"
    assert SuiteRef.model_fields["config"].is_required()  # the one required non-kind field: the path


yaml_values = st.recursive(
    st.none() | st.booleans() | st.integers(-10, 10**6) | st.floats(allow_nan=True) | st.text(max_size=12),
    lambda children: (
        st.lists(children, max_size=4)
        | st.dictionaries(
            st.sampled_from(
                [
                    "kind",
                    "plant",
                    "method",
                    "name",
                    "seed",
                    "expect",
                    "budget",
                    "l2",
                    "sensor",
                    "lengths",
                    "lt",
                    "evaluate",
                    "n_targets",
                    "x",
                ]
            )
            | st.text(max_size=6)
            | st.integers(-3, 3)
            | st.booleans(),
            children,
            max_size=5,
        )
    ),
    max_leaves=20,
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(value=yaml_values)
def test_arbitrary_yaml_values_never_raise_anything_but_spec_error(value):
    text = yaml.safe_dump(value)
    try:
        data = parse_yaml(text, "<h>")
        validate_spec(data, "<h>")
    except SpecError as exc:
        assert exc.problems and all(p.startswith("<h>") and "\n" not in p for p in exc.problems)


@settings(max_examples=300, deadline=None)
@given(text=st.text(alphabet=st.sampled_from(list("ab:{}[]-&*!|>'\"#\n ,.%@1kind")), max_size=60))
def test_arbitrary_text_never_raises_anything_but_spec_error(text):
    try:
        validate_spec(parse_yaml(text, "<t>"), "<t>")
    except SpecError as exc:
        assert all(p.startswith("<t>") for p in exc.problems)


def test_merge_keys_may_be_overridden_but_plain_duplicates_may_not(write):
    text = "base: &b {kind: arm3, l2: 0.4}\nplant:\n  <<: *b\n  l2: 0.6\n"
    data = parse_yaml(text, "<m>")
    assert data["plant"] == {"kind": "arm3", "l2": 0.6}
    with pytest.raises(SpecError, match="duplicate key 'l2'"):
        parse_yaml("plant:\n  <<: {kind: arm3}\n  l2: 0.6\n  l2: 0.7\n", "<m>")


def test_a_set_below_a_defaulted_sub_model_changes_one_value_of_the_default():
    from pathlib import Path

    from nrc_cli.spec import load

    here = Path(__file__).resolve().parent.parent / "configs" / "soft-arm-nominal.yaml"
    [(_, spec)] = load(here, ["plant.sensor.noise_px=0", "plant.nominal.braid_deg=0.5"])
    assert spec.plant.sensor.noise_px == 0.0
    assert spec.plant.sensor.left.focal_px == 800.0 and spec.plant.sensor.left.position == (1.9, -1.0, 1.2)
    assert spec.plant.nominal.braid_deg == 0.5 and spec.plant.nominal.mass_scale == 1.0


def _field_values(model) -> st.SearchStrategy:
    """Mappings of some of a config model's own keys (and a stranger) to arbitrary YAML values."""
    keys = [k for k in model.model_fields if k != "kind"] + ["not_a_key"]
    return st.dictionaries(st.sampled_from(keys), yaml_values, max_size=3)


def _outcome(model, data):
    from pydantic import ValidationError

    from nrc_cli.spec import format_errors

    try:
        return model.model_validate(data).model_dump(mode="json")
    except ValidationError as exc:
        return format_errors(exc, model)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_a_spec_narrowed_to_its_kinds_validates_as_the_whole_model_does(data):
    """``nrc validate`` checks a spec with the model narrowed to its plant and method (so that it
    imports two modules, not fifty): the same spec, or the same error lines, as the whole model."""
    from nrc_cli.methods import METHODS
    from nrc_cli.plants import PLANTS
    from nrc_cli.spec import narrowed

    plant = data.draw(st.sampled_from(list(PLANTS)))
    method = data.draw(st.sampled_from([m.config_model for m in METHODS]))
    top_keys = st.sampled_from(["seed", "budget", "evaluate", "expect", "name", "x"])
    top = data.draw(st.dictionaries(top_keys, yaml_values, max_size=2))
    spec = top | {
        "plant": {"kind": plant.model_fields["kind"].annotation.__args__[0], **data.draw(_field_values(plant))},
        "method": {"kind": method.model_fields["kind"].annotation.__args__[0], **data.draw(_field_values(method))},
    }
    assert _outcome(narrowed(plant, method), spec) == _outcome(ExperimentSpec, spec)


def test_a_validated_spec_is_the_whole_models_own_and_pickles(write):
    import pickle

    spec = validate_spec({"plant": {"kind": "soft-arm"}, "method": {"kind": "muscle-feedback-error"}}, "<p>")
    assert type(spec) is ExperimentSpec
    assert pickle.loads(pickle.dumps(spec)) == spec
    assert spec == ExperimentSpec.model_validate(spec.model_dump(mode="json"))
