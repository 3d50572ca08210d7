"""The notebook-style example of docs/analysis.md runs as written (doctest), so it cannot rot."""

import doctest
import warnings


def test_docs_analysis_example_runs(repo_root, monkeypatch):
    monkeypatch.chdir(repo_root)  # the example opens the shipped reference dump by its path in the repository
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # MDAnalysis: guessed masses, no dt (the example's own Universe)
        res = doctest.testfile(str(repo_root / "docs" / "analysis.md"), module_relative=False,
                               optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS, verbose=False)
    assert res.attempted >= 10
    assert res.failed == 0
