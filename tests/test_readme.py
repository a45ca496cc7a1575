"""The README's Python examples run as written."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_blocks_run():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert len(blocks) >= 2
    ns = {}
    for code in blocks:
        exec(compile(code, "README.md", "exec"), ns)  # noqa: S102
    res = ns["res"]
    assert res.status == "completed"
    assert [e.kind for e in res.events] == ["stick"]   # the ball's slip-to-roll
    assert abs(res.energy[-1] + res.E_diss[-1] - res.energy[0]) < 1e-7 * res.energy[0]


def test_readme_commands_match_ci():
    text = README.read_text()
    ci = (README.parent / ".ci" / "run").read_text()
    test_cmd = 'pip install -e ".[test]" && pytest'
    assert test_cmd in text and test_cmd in ci
    assert "pip install -e . && multifric reproduce" in text


def test_readme_sweep_samples_are_valid_scenes():
    # the Dask sweep block is not run here (tests/test_sweep.py runs sweeps); its Latin
    # hypercube's every sample must build its scene (mu_s in (0.3, 0.9) against the
    # rattleback's mu_k = 0.8 once made 167 of 200 rows "not run")
    import multifric as mf
    block = next(b for b in re.findall(r"```py\n(.*?)```", README.read_text(), re.S)
                 if "latin_hypercube" in b)
    line = next(ln.strip() for ln in block.splitlines() if "latin_hypercube" in ln)
    scene = re.search(r'mf\.sweep\("(\w[\w-]*)", samples=lhs', block).group(1)
    ns = {"mf": mf}
    exec(line, ns)  # noqa: S102
    rows = ns["lhs"]
    rows = rows.to_dict("records") if hasattr(rows, "to_dict") else rows
    assert len(rows) == 200
    for row in rows:
        mf.scenes.build(scene, **row)
