"""nrc from Python: run, load, sweep, read_run, the registries, and the result object."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

import nrc_cli as nrc
from nrc_cli.cli import app
from nrc_cli.errors import NrcError, SpecError

from .conftest import ROOT

PLANAR = ROOT / "configs" / "analytic-ik-planar.yaml"


def test_run_takes_str_and_path_and_gives_metrics_claims_and_a_verdict():
    by_str = nrc.run(str(PLANAR), set={"evaluate.n_targets": 200})
    by_path = nrc.run(PLANAR, set=["evaluate.n_targets=200"])
    assert by_str.metrics == by_path.metrics and by_str.passed is True
    assert by_str.metrics["pos_err_max_mm"] < 1e-3
    assert {c["status"] for c in by_str.claims} == {"holds"} and all("text" in c for c in by_str.claims)
    assert by_str.spec.seed == 3 and by_str.status == "ok"


def test_the_seed_drives_the_result_and_seeds_make_one_result_over_them():
    spec = ROOT / "configs" / "ffn-specialised-planar.yaml"
    quick = {"expect": {}, "evaluate.n_targets": 100}
    a = nrc.run(spec, set=quick, seed=5, quick=True)
    b = nrc.run(spec, set=quick, seed=5, quick=True)
    c = nrc.run(spec, set=quick, seed=6, quick=True)
    assert a.metrics == b.metrics and a.metrics != c.metrics
    many = nrc.run(spec, set=quick, seeds=[5, 6], quick=True)
    assert [r.spec.seed for r in many.runs] == [5, 6]
    assert many.runs[0].metrics == a.metrics and many.runs[1].metrics == c.metrics
    assert set(many.history) and many.history.keys() == a.history.keys()


def test_seeds_run_every_bundled_spec_its_claims_about_the_mean_unless_they_say(write):
    """A claim without over: on a seeds run is about the mean, judged on its bound (the README's
    nrc.run(path, seeds=5)); every bundled spec takes seeds so, from any working folder."""
    many = nrc.run(PLANAR, seeds=2, quick=True, set={"evaluate.n_targets": 50})
    assert [r.spec.seed for r in many.runs] == [3, 4]
    assert {c["over"] for c in many.claims} == {"mean"} and all("of 2 seeds" in c["text"] for c in many.claims)
    for config in sorted((ROOT / "configs").glob("*.yaml")):
        specs = nrc.load(config, set={"seeds": 3})
        assert all(s.multi_seed for s in (specs if isinstance(specs, list) else [specs])), config
    said = write("name: m\nseeds: 3\nplant: {kind: planar-arm}\nmethod: {kind: analytic-ik}\n"
                 "expect: {pos_err_max_mm: {lt: 1.0e-3, over: max}}\n")  # fmt: skip
    assert [c["over"] for c in nrc.run(said, quick=True).claims] == ["max"]


def test_a_bad_spec_raises_the_command_lines_sentence(write):
    bad = write("name: bad\nplant: {kind: planar-arm}\nmethod: {kind: analytic-ik, tolerance_mm: -1}\n")
    with pytest.raises(SpecError) as err:
        nrc.run(bad)
    r = CliRunner().invoke(app, ["validate", str(bad)])
    assert r.exit_code == 2 and str(err.value).strip() == r.stderr.strip()
    with pytest.raises(NrcError, match=r"method.lr"):
        nrc.run(PLANAR, set={"method.lr": 0.1})  # analytic-ik has no learning rate
    with pytest.raises(NrcError, match=r"give a spec file's path"):
        nrc.run(42)


def test_a_spec_object_or_a_dict_runs_too():
    spec = nrc.load(PLANAR)
    assert type(spec).__name__ == "ExperimentSpec" and spec.name == "analytic-ik-planar"
    from_spec = nrc.run(spec, set={"evaluate.n_targets": 50})
    from_dict = nrc.run({"name": "inline", "seed": 3, "plant": {"kind": "planar-arm"},
                         "method": {"kind": "analytic-ik"}, "evaluate": {"n_targets": 50}})  # fmt: skip
    assert from_spec.passed and from_dict.passed and from_dict.name == "inline"
    suite = nrc.load(ROOT / "experiments.yaml")
    assert isinstance(suite, list) and len(suite) > 50


def test_a_suite_compares_its_runs_and_a_result_is_found_by_name(write):
    suite = write(
        f"suite: two\nexperiments:\n  - config: {PLANAR}\n    set: {{evaluate.n_targets: 50}}\n"
        f"  - config: {PLANAR}\n    name: again\n    set:\n      evaluate.n_targets: 50\n"
        "      expect: {pos_err_mean_mm: {le: {of: analytic-ik-planar, times: 1.0}}}\n",
        "suite.yaml",
    )
    out = nrc.run(suite)
    assert [r.name for r in out] == ["analytic-ik-planar", "again"] and out.passed is True
    [claim] = out["again"].claims
    assert claim["against"] and claim["status"] == "holds"
    with pytest.raises(KeyError, match=r"no experiment named"):
        out["nope"]


def test_figures_save_and_read_run_show_the_same(tmp_path):
    result = nrc.run(ROOT / "configs" / "som-jacobian.yaml", set={"budget.trials": 300, "method.shape": [3, 4, 2]},
                     quick=True, seed=1)  # fmt: skip
    figs = result.figures()
    assert {"reach", "learning_curve", "lattice"} <= set(figs)
    assert type(figs["lattice"]).__name__ == "Figure"
    folder = result.save(tmp_path)
    assert (folder / "metrics.json").is_file() and (folder / "lattice.png").is_file()
    back = nrc.read_run(folder)
    assert back.metrics == result.metrics and back.claims == result.claims
    page = back._repr_html_()
    assert "som-jacobian" in page and "pos_err_mean_mm" in page and "data:image/png;base64," in page
    assert "<table>" in result._repr_html_() and repr(result).startswith("<nrc Result som-jacobian")


def test_read_run_takes_back_what_save_returns_one_seed_or_several_or_a_suite(tmp_path, write):
    quick = {"evaluate.n_targets": 30}
    one = nrc.run(PLANAR, set=quick, seed=2)
    folder = one.save(tmp_path / "one")
    assert folder.name.endswith("-s2") and nrc.read_run(folder).metrics == one.metrics
    many = nrc.run(PLANAR, set=quick, seeds=3)
    back = nrc.read_run(many.save(tmp_path / "many"))
    assert [r.spec.seed for r in back.runs] == [3, 4, 5] and back.claims == many.claims
    call = json.loads(next((tmp_path / "many").rglob("provenance.json")).read_text())["command"]
    assert (
        call.startswith("python: nrc_cli.run(")
        and "seeds=3" in call
        and call.endswith(".save('" + str(tmp_path / "many") + "')")
    )
    suite = write(
        f"experiments:\n  - config: {PLANAR}\n  - {{config: {PLANAR}, name: other, set: {{seed: 9}}}}\n", "s.yaml"
    )
    results = nrc.run(suite, set=quick)
    again = nrc.read_run(results.save(tmp_path / "suite"))
    assert [r.name for r in again] == ["analytic-ik-planar", "other"] and again["other"].metrics == results[
        "other"
    ].metrics


def test_save_writes_run_folders_only_when_asked(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    nrc.run(PLANAR, set={"evaluate.n_targets": 20})
    assert not (tmp_path / "runs").exists()
    nrc.run(PLANAR, set={"evaluate.n_targets": 20}, save=True, out=tmp_path / "mine")
    assert list((tmp_path / "mine" / "analytic-ik-planar").glob("*/metrics.json"))


def test_to_pandas_gives_one_row_per_seed():
    import pandas as pd  # the dev extra has it; not a dependency of nrc

    many = nrc.run(PLANAR, set={"evaluate.n_targets": 20, "expect": {}}, seeds=[1, 2])
    frame = many.to_pandas()
    assert isinstance(frame, pd.DataFrame) and list(frame.index) == [1, 2] and "pos_err_mean_mm" in frame


def test_sweep_mirrors_the_command_line(tmp_path):
    spec = ROOT / "configs" / "analytic-ik-planar.yaml"
    out = nrc.sweep(spec, {"evaluate.n_targets": [20, 40]}, metrics=["pos_err_max_mm"], out=tmp_path / "sw")
    assert [row["evaluate.n_targets"] for row in out.rows] == [20, 40]
    assert (tmp_path / "sw" / "sweep.jsonl").is_file() and "<table>" in out._repr_html_()
    assert all(row["seeds_ok"] == 1 and row["pos_err_max_mm_mean"] < 1e-3 for row in out.rows)


def test_a_sweep_run_that_raises_is_a_row_that_says_so_and_the_sweep_goes_on(tmp_path, monkeypatch):
    from nrc_cli import runner

    real = runner.run

    def flaky(spec, **kw):
        if spec.evaluate.n_targets == 20:
            raise RuntimeError("the plant fell over")
        return real(spec, **kw)

    monkeypatch.setattr(runner, "run", flaky)
    spec = ROOT / "configs" / "analytic-ik-planar.yaml"
    out = nrc.sweep(spec, {"evaluate.n_targets": [20, 40]}, metrics=["pos_err_max_mm"], out=tmp_path / "sw")
    assert [row["seeds_ok"] for row in out.rows] == [0, 1]
    lines = [json.loads(line) for line in (tmp_path / "sw" / "sweep.jsonl").read_text().splitlines()]
    assert [r["status"] for r in lines] == ["error", "ok"] and lines[0]["error"] == "RuntimeError: the plant fell over"


def test_the_registries_are_listed_as_on_the_command_line():
    r = CliRunner().invoke(app, ["list-methods", "--format", "json"])
    assert nrc.list_methods() == json.loads(r.stdout)
    names = [m["name"] for m in nrc.list_methods()]
    assert "soft-arm" in [p["name"] for p in nrc.list_plants()]
    from nrc_cli.methods import METHODS  # the package is still the registry's home

    assert len(METHODS) == len(names)


def test_importing_the_command_line_loads_neither_matplotlib_nor_scipy():
    code = "import sys, nrc_cli.cli; print(sorted(m for m in ('matplotlib', 'scipy', 'numpy', 'pydantic', 'rich') if m in sys.modules))"  # noqa: E501
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert json.loads(out.replace("'", '"')) == []
    code = "import sys, nrc_cli.methods, nrc_cli.spec; print(sorted(m for m in ('matplotlib', 'scipy') if m in sys.modules))"  # noqa: E501
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert json.loads(out.replace("'", '"')) == []  # validating a spec needs neither


def test_the_library_functions_take_a_path_as_text_too(tmp_path, monkeypatch):
    """The issue's first try from Python: ``nrc_cli.spec.load("configs/...")`` was an
    AttributeError on the str."""
    from nrc_cli import artifacts, compare, runner, spec, sweeps

    monkeypatch.chdir(ROOT)
    [(source, loaded)] = spec.load("configs/analytic-ik-planar.yaml")
    assert source == "configs/analytic-ik-planar.yaml" and loaded.name == "analytic-ik-planar"
    assert spec.read_yaml("configs/analytic-ik-planar.yaml")["method"]["kind"] == "analytic-ik"
    assert len(sweeps.build("configs/analytic-ik-planar.yaml", ["evaluate.n_targets=10,20"], None).points) == 2
    result = runner.run(loaded.model_copy(update={"evaluate": loaded.evaluate.model_copy(update={"n_targets": 20})}))
    folder = artifacts.write_run(result, str(tmp_path), "test")
    assert artifacts.is_run(str(folder))
    assert compare.read_metrics(str(folder)) == artifacts.read_run(str(folder)).metrics


def test_validating_a_spec_imports_its_own_plant_and_method_and_no_other():
    """``nrc validate`` of one spec narrows the spec model to its kinds: of the registries'
    modules it imports the method's and the plant's (and what they build on), no other."""
    code = (
        "import sys; from nrc_cli.cli import app\n"
        f"try: app(['validate', {str(ROOT / 'configs' / 'soft-arm-fel.yaml')!r}])\n"
        "except SystemExit as exc: assert exc.code == 0, exc.code\n"
        "from nrc_cli.methods import METHODS; from nrc_cli.plants import PLANTS\n"
        "for r in (METHODS, PLANTS):\n"
        "    print(sorted(n for n in r.names() if r.module_of(n) in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.splitlines()
    assert out[-2:] == ["['muscle-feedback-error']", "['arm3', 'soft-arm']"]  # the soft arm is built on arm3


def test_nrc_init_copies_the_bundled_suite_and_refuses_to_overwrite(tmp_path):
    r = CliRunner().invoke(app, ["init", str(tmp_path / "chapter")])
    assert r.exit_code == 0, r.stderr
    suite = tmp_path / "chapter" / "experiments.yaml"
    assert suite.read_text() == (ROOT / "experiments.yaml").read_text()
    assert (tmp_path / "chapter" / "configs" / "rooms" / "kitchen.txt").is_file()
    suite.write_text(suite.read_text() + "# mine\n")
    again = CliRunner().invoke(app, ["init", str(tmp_path / "chapter")])
    assert again.exit_code == 2 and "already there" in again.stderr and "nothing was written" in again.stderr
    assert suite.read_text().endswith("# mine\n")
    ok = CliRunner().invoke(app, ["validate", str(suite)])
    assert ok.exit_code == 0, ok.stderr


def test_run_with_no_path_runs_the_bundled_suite(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(app, ["run", "--quick", "--only", "analytic-ik-planar", "--no-save", "--format", "json"])
    assert r.exit_code == 0, r.stderr
    [run] = json.loads(r.stdout)
    assert run["name"] == "analytic-ik-planar" and run["status"] == "ok"


def test_the_wheel_carries_the_chapter_and_its_suite_runs_outside_the_repository(tmp_path):
    """Build the wheel, install it into a fresh virtualenv (its dependencies from this one), and
    there, far from the repository: ``nrc validate`` the bundled suite (every entry finds its
    config); ``nrc run --quick`` the entries that must end collapsed or diverged (each ends as
    its spec says) and one of several seeds (a folder per seed); then ``nrc init`` and a smoke
    run of a copied config that reads room files. (Every config runs quick in test_cli; the
    whole suite is the README's main job.)"""
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(ROOT)],
                   check=True, capture_output=True)  # fmt: skip
    [wheel] = wheels.glob("nrc-*.whl")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    site = Path(subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())  # fmt: skip
    ours = [p for p in sys.path if p.endswith("site-packages")]
    (site / "deps.pth").write_text("\n".join(ours) + "\n")  # numpy & co. from here; nrc only from the wheel
    subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps", "-q", str(wheel)],
                   check=True, capture_output=True)  # fmt: skip
    away = tmp_path / "elsewhere"
    away.mkdir()
    where = subprocess.run([str(py), "-c", "import nrc_cli; print(nrc_cli.__file__)"], cwd=away,
                           capture_output=True, text=True, check=True).stdout  # fmt: skip
    assert str(site) in where, where  # the installed copy, not the repository's
    nrc_bin = str(venv / "bin" / "nrc")
    bundled = site / "nrc_cli" / "chapter" / "experiments.yaml"
    expected = {spec.name: spec.expect_status for spec in nrc.load(ROOT / "experiments.yaml")}
    valid = subprocess.run([nrc_bin, "validate", str(bundled), "--format", "json"], cwd=away,
                           capture_output=True, text=True)  # fmt: skip
    assert valid.returncode == 0, valid.stderr
    assert len(json.loads(valid.stdout)) == len(expected)
    # a collapse takes learning to happen (the book's SOM rule needs more than the quick 500
    # trials to pull its postures together): at a smoke budget such an entry may still be ok
    allowed = {name: {"ok", "collapsed"} if want == "collapsed" else {want} for name, want in expected.items()}
    caught = [name for name, want in expected.items() if want != "ok"]
    assert {"diverged", "collapsed"} <= {expected[name] for name in caught}  # the suite shows both being caught
    only = [arg for name in (*caught, "dls-ik-arm3") for arg in ("--only", name)]  # and one of 5 seeds
    r = subprocess.run([nrc_bin, "run", "--quick", *only, "--out", "runs", "--format", "json"], cwd=away,
                       capture_output=True, text=True)  # fmt: skip
    assert r.returncode == 0, r.stderr
    runs = json.loads(r.stdout)
    assert {x["name"] for x in runs} >= set(caught) and all(x["passed"] for x in runs), r.stderr
    assert [(x["name"], x["status"]) for x in runs if x["status"] not in allowed[x["name"]]] == []
    assert any(x["status"] == "collapsed" for x in runs)  # and indirect learning collapses even here
    folders = [away / s["run_dir"] for x in runs for s in x.get("per_seed", [x])]
    assert all(f.is_dir() for f in folders) and len(folders) > len(runs)  # a folder per seed
    init = subprocess.run([nrc_bin, "init", "mine"], cwd=away, capture_output=True, text=True)
    assert init.returncode == 0 and (away / "mine" / "configs" / "soft-arm-som.yaml").is_file(), init.stderr
    drawn = subprocess.run([nrc_bin, "run", "configs/hopfield-map-drawn.yaml", "--quick", "--no-save"],
                           cwd=away / "mine", capture_output=True, text=True)  # fmt: skip
    assert drawn.returncode == 0, drawn.stderr  # its room files came with the wheel and with init


def test_the_stored_listing_is_what_the_registries_say():
    """``nrc list-methods``, ``list-plants`` and ``schema`` answer a fresh process from
    nrc_cli/listing.json (so as not to import every method); it must be what the registries
    say now: after changing a method's declarations, run ``python -m nrc_cli.listing``."""
    from nrc_cli import listing

    stored = json.loads(listing.STORED.read_text())
    assert stored == json.loads(json.dumps(listing.live())), "nrc_cli/listing.json is stale: python -m nrc_cli.listing"


def test_each_registry_entry_is_where_its_list_says_and_every_method_file_is_listed():
    """The registries name each entry and its module (imported when first asked for): a name
    that is not its class's own, or a method file no list names, is a mistake found here."""
    import importlib
    import pkgutil

    from nrc_cli.methods import METHODS
    from nrc_cli.methods.base import Method
    from nrc_cli.plants import PLANTS

    for registry in (METHODS, PLANTS):
        assert [entry.name for entry in registry] == registry.names()
    for package in (importlib.import_module("nrc_cli.plants"), importlib.import_module("nrc_cli.methods")):
        for name in package.__all__:  # exported lazily, and shown to tab completion
            assert getattr(package, name) is not None and name in dir(package)
    listed = {m for m in METHODS}
    package = importlib.import_module("nrc_cli.methods")
    for info in pkgutil.walk_packages(package.__path__, "nrc_cli.methods."):
        module = importlib.import_module(info.name)
        for obj in vars(module).values():
            if (
                isinstance(obj, type)
                and issubclass(obj, Method)
                and obj.__module__ == info.name
                and "name" in vars(obj)
            ):
                assert obj in listed, f"{obj.__name__} ({info.name}) is not in METHODS"


def test_a_fresh_process_lists_from_the_stored_listing_without_the_registries():
    code = (
        "import sys, json, io, contextlib; from nrc_cli.cli import app\n"
        "buf = io.StringIO()\n"
        "with contextlib.redirect_stdout(buf):\n"
        "    try: app(['list-methods', '--format', 'json'])\n"
        "    except SystemExit: pass\n"
        "print(len(json.loads(buf.getvalue())), 'nrc_cli.methods' in sys.modules, 'numpy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == [str(len(nrc.list_methods())), "False", "False"]


def test_a_suites_results_go_to_pandas_a_row_per_experiment_and_seed(write):
    import pandas  # noqa: F401  (the dev extra has it; not a dependency of nrc)

    suite = write(
        f"suite: two\nexperiments:\n  - config: {PLANAR}\n"
        "    set: {evaluate.n_targets: 20, expect: {}, seeds: [3, 4]}\n"
        f"  - config: {PLANAR}\n    name: again\n    set: {{evaluate.n_targets: 20}}\n",
        "suite.yaml",
    )
    frame = nrc.run(suite).to_pandas()
    assert list(frame.index) == [("analytic-ik-planar", 3), ("analytic-ik-planar", 4), ("again", 3)]
