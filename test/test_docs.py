"""The documentation against the evidence: the result documents are what the committed result
files give, every result file they cite exists and says where it came from, and the README
stays a user's guide."""

from __future__ import annotations

import json
import re
import subprocess
import sys

from conftest import ROOT

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def test_results_and_performance_are_what_the_result_files_give():
    done = subprocess.run([sys.executable, str(ROOT / "bench" / "make_results.py"), "--check"], capture_output=True,
                          text=True, timeout=120, cwd=ROOT)
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_api_and_configuration_references_are_what_the_code_documents():
    """docs/api.md and docs/config.md are current, and every name of the public API has a docstring."""
    done = subprocess.run([sys.executable, str(ROOT / "bench" / "make_reference.py"), "--check"], capture_output=True,
                          text=True, timeout=120, cwd=ROOT)
    assert done.returncode == 0, done.stdout + done.stderr


def test_every_setting_is_in_the_configuration_reference_with_its_default():
    from fsa_evolve.config import FIELDS

    settings, tasks = (ROOT / "docs" / "config.md").read_text().split("## What each built-in task sets differently")
    rows = {line.split("|")[1].strip(" `"): line.split("|")[2].strip()
            for line in settings.splitlines() if line.startswith("| `")}
    assert set(rows) == set(FIELDS)
    assert rows["population"] == "100" and rows["target_success"] == "none" and rows["resample"] == "false"
    own = {line.split("|")[1].strip(" `"): line.split("|")[2].strip() for line in tasks.splitlines()
           if line.startswith("| `")}
    assert own["reach"] == "`trials: 20`, `target_fitness: 0.04`, `target_success: 0.95`", own


def test_every_cited_result_file_exists_and_records_its_provenance():
    """A file cited "as of" a commit is one retired since: it is read from that commit."""
    found = {m for doc in DOCS for m in re.findall(r"bench/results/([\w.-]+\.json)`?(?: as of ([0-9a-f]{7,40}))?",
                                                      doc.read_text())}
    retired = {name: commit for name, commit in found if commit}
    cited = {name for name, _ in found if name not in retired}
    assert {"upload.json", "drake_odds.json", "seeds-reach.json", "swarm_experiments.json", "engine.json"} <= cited
    for name in sorted(cited | set(retired)):
        if name in retired:
            shown = subprocess.run(["git", "show", f"{retired[name]}:bench/results/{name}"], cwd=ROOT,
                                   capture_output=True, text=True)
            assert shown.returncode == 0, (name, retired[name], shown.stderr)
            data = json.loads(shown.stdout)
        else:
            data = json.loads((ROOT / "bench" / "results" / name).read_text())
        for key in ("command", "commit", "date", "machine"):
            assert data.get(key), (name, key)


def test_the_readme_is_a_users_guide():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 400
    assert text.splitlines()[0] == "# fsa_evolve"
    assert "make evolve" in text and "make test" in text
