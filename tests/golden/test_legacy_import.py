"""`coro import-legacy` and `coro analyze` on the study's published data, good and broken."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from tests.conftest import assert_one_line_error, coro, imported_legacy, snapshot

pytestmark = pytest.mark.golden


@pytest.fixture(scope="module")
def imported(legacy_dir, tmp_path_factory) -> Path:
    store = tmp_path_factory.mktemp("store")
    assert "2 job(s) written" in imported_legacy(legacy_dir, store)
    return store


def test_analyze_reproduces_the_study_numbers(imported):
    r = coro("analyze", "--store", str(imported), "--json")
    assert r.returncode == 0, r.stderr
    (s,) = json.loads(r.stdout)
    assert s.pop("inference")["decomposition"]["n_pairs"] == 930  # issue 22's, checked elsewhere
    assert list(s) == [
        "gamma",
        "n_robots",
        "n_pairs",
        "feedback_ran",
        "sync_success_count",
        "sync_success",
        "learn_success_count",
        "learn_success",
        "learn_success_ran",
        "median_stability_sync",
        "median_stability_learned",
        "mannwhitney_p",
        "within_learner_std_sync",
        "within_teacher_std_sync",
        "within_learner_std_learned",
        "within_teacher_std_learned",
        "learned_stage",
        "replicate",
        "replicates",
    ]
    assert s["learned_stage"] == "paper"
    assert (s["replicate"], s["replicates"]) == (0, None)  # the study's sweep is run once
    assert (s["gamma"], s["n_robots"], s["n_pairs"], s["feedback_ran"]) == (10.0, 31, 930, 658)
    assert (s["sync_success_count"], s["learn_success_count"]) == (432, 156)
    assert s["sync_success"] == pytest.approx(432 / 930)
    assert s["learn_success"] == pytest.approx(156 / 930)
    assert s["learn_success_ran"] == pytest.approx(156 / 658)
    assert s["median_stability_sync"] == pytest.approx(0.664, abs=5e-4)
    assert s["median_stability_learned"] == pytest.approx(0.760, abs=5e-4)
    assert s["mannwhitney_p"] == pytest.approx(0.0018, abs=5e-5)
    assert s["within_learner_std_sync"] == pytest.approx(0.0935, abs=5e-5)
    assert s["within_teacher_std_sync"] == pytest.approx(0.1604, abs=5e-5)
    assert s["within_learner_std_learned"] == pytest.approx(0.0870, abs=5e-5)
    assert s["within_teacher_std_learned"] == pytest.approx(0.1760, abs=5e-5)


def test_readable_table_shows_the_paper_beside_ours(imported):
    r = coro("analyze", "--store", str(imported))
    assert r.returncode == 0
    assert "46.5 %" in r.stdout and "43.5 %" in r.stdout and "992" in r.stdout


def test_importing_twice_does_no_work(imported, legacy_dir):
    before = snapshot(imported)
    r = coro("import-legacy", str(legacy_dir), "--store", str(imported))
    assert r.returncode == 0 and "0 job(s) written, 2 already done" in r.stdout
    assert snapshot(imported) == before


def test_robots_table_lists_the_36_published_robots(imported, manifest):
    import pyarrow.parquet as pq

    (path,) = list((imported / "jobs" / "legacy-robots").rglob("robots.parquet"))
    rows = pq.read_table(path).to_pylist()
    assert len(rows) == 36
    for row in rows:
        kind, index = row["robot_id"].split("_")
        ind = manifest["individuals"][kind][int(index)]
        assert row["cpg_body"] == ind["cpg_body"] and row["filter"] == ind["filter"]
        assert row["base_period"] == ind["base_period"]


@pytest.fixture
def broken_copy(legacy_dir, tmp_path) -> Path:
    dest = tmp_path / "legacy"
    shutil.copytree(legacy_dir, dest)
    for p in dest.rglob("*"):
        p.chmod(0o755 if p.is_dir() else 0o644)
    return dest


def test_missing_folder(imported, tmp_path):
    before = snapshot(imported)
    r = coro("import-legacy", str(tmp_path / "nope"), "--store", str(imported))
    assert_one_line_error(r, "nope", "not found")
    assert snapshot(imported) == before


def test_folder_without_the_expected_files(imported, tmp_path):
    (tmp_path / "empty").mkdir()
    before = snapshot(imported)
    r = coro("import-legacy", str(tmp_path / "empty"), "--store", str(imported))
    assert_one_line_error(r, "paper2_data")
    assert snapshot(imported) == before


def test_truncated_table(imported, broken_copy):
    path = broken_copy / "paper4_data" / "singlet_adaptthresh4_sync_free_diff.txt"
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:40]) + "\n" + lines[40][: len(lines[40]) // 2] + "\n")
    before = snapshot(imported)
    r = coro("import-legacy", str(broken_copy), "--store", str(imported))
    assert_one_line_error(r, "singlet_adaptthresh4_sync_free_diff.txt")
    assert snapshot(imported) == before


def test_short_line_in_a_table(imported, broken_copy):
    path = broken_copy / "paper4_data" / "singlet_adaptthresh4_mean_input.txt"
    lines = path.read_text().splitlines()
    lines[5] = ", ".join(lines[5].split(", ")[:10])
    path.write_text("\n".join(lines) + "\n")
    r = coro("import-legacy", str(broken_copy), "--store", str(imported))
    assert_one_line_error(r, "singlet_adaptthresh4_mean_input.txt:6", "expected 18 values")


def test_malformed_genotype_line(imported, broken_copy):
    path = broken_copy / "hexdata" / "unityhex_run2_brain1_final.txt"
    lines = path.read_text().splitlines()
    lines[2] = lines[2].replace(",", ";", 3)
    path.write_text("\n".join(lines) + "\n")
    before = snapshot(imported)
    r = coro("import-legacy", str(broken_copy), "--store", str(imported))
    assert_one_line_error(r, "unityhex_run2_brain1_final.txt:3", "malformed genotype")
    assert snapshot(imported) == before


def test_gene_out_of_range(imported, broken_copy):
    path = broken_copy / "paper2_data" / "unityshort_run1_brain1.txt"
    text = path.read_text().replace("body parameters:[4, ", "body parameters:[14, ", 1)
    path.write_text(text)
    r = coro("import-legacy", str(broken_copy), "--store", str(imported))
    assert_one_line_error(r, "unityshort_run1_brain1.txt:1", "outside 0..10")


def test_unknown_option_is_a_usage_error(imported):
    r = coro("analyze", "--bogus", "--store", str(imported))
    assert r.returncode == 2


def test_debug_shows_the_traceback(tmp_path):
    r = coro("import-legacy", str(tmp_path / "nope"), "--store", str(tmp_path / "s"), "--debug")
    assert r.returncode == 1 and "Traceback" in r.stderr


def test_analyze_on_an_empty_store(tmp_path):
    assert_one_line_error(coro("analyze", "--store", str(tmp_path)), "no pair sweeps")


def test_analyze_reports_a_corrupt_table_with_its_path(imported, tmp_path):
    store = tmp_path / "copy"
    shutil.copytree(imported, store)
    (path,) = list((store / "jobs" / "legacy-pairs").rglob("pairs.parquet"))
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    assert_one_line_error(coro("analyze", "--store", str(store)), str(path), "corrupt")


def test_a_folder_laid_out_as_the_authors_repository_imports_as_it_is(
    legacy_dir, imported, tmp_path
):
    """The authors' repository (github.com/aszorko/COROBOREES, branch Paper4) keeps the data in
    its CPG folder beside the code: that folder, with its other files, imports unchanged."""
    cpg = tmp_path / "COROBOREES" / "CPG"
    cpg.mkdir(parents=True)
    for name in ("paper2_data", "hexdata", "paper4_data"):
        (cpg / name).symlink_to(legacy_dir / name, target_is_directory=True)
    (cpg / "matsuoka_quad.py").write_text("# the authors' code lives here too\n")
    (cpg / "unitytest").mkdir()
    store = tmp_path / "store"
    r = coro("import-legacy", str(cpg), "--store", str(store))
    assert r.returncode == 0, r.stderr
    assert "robots: 36" in r.stdout and "2 job(s) written" in r.stdout
    keys = lambda root: sorted(p.name for p in (root / "jobs").glob("legacy-*/*/*"))  # noqa: E731
    assert keys(store) == keys(imported)
