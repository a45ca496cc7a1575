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
