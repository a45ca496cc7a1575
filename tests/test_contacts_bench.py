"""``multifric bench contacts`` (issue 9): the islands/feet cost tables and the contact-scene
cost table.  Timings are never asserted (shared machine); what is checked is that the
records are the engine's own counts and that the islands really are independent solves."""

from __future__ import annotations

import json

import numpy as np
import pytest

import multifric as mf
from multifric.cli import main
from multifric.contact import scenes as cs
from multifric.contact.bench import ready, spheres_scene
from multifric.contact.world import BODY_STATES


def test_bench_contacts_quick_writes_every_registered_scene(tmp_path, capsys):
    assert main(["bench", "contacts", "--quick", "--repeats", "1", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    recs = json.loads((tmp_path / "bench_contacts.json").read_text())
    md = (tmp_path / "bench_contacts.md").read_text()
    assert md.strip() in out
    isl = [r for r in recs if r["table"] == "islands"]
    assert [r["n_spheres"] for r in isl] == [1, 10, 100]
    assert [r["closed_contacts"] for r in isl] == [1, 10, 100]
    assert "per_sphere_ratio" in isl[-1] and isl[-1]["per_sphere_ratio"] > 0
    ft = [r for r in recs if r["table"] == "feet"]
    assert [r["n_feet"] for r in ft] == list(range(1, 9))
    # 2+ sticking point contacts have more rows than a rigid body's 6 freedoms allow
    # independently (rotation about the line through two points is free): redundant
    assert all(r["redundant"] == (r["sticking"] >= 2) for r in ft)
    # every scene of the registry (the impact scenes of issue 10 included) has a row whose
    # cost is that of the same plain run (counted by the engine, not by the bench)
    rows = [r for r in recs if r["table"] == "scenes"]
    assert [r["scene"] for r in rows] == list(cs.SCENES)
    for name in ("bouncing-ball", "superball", "billiards", "newtons-cradle"):
        assert f"| {name} |" in md
    for r in rows[:3]:
        res = mf.contact.simulate(cs.build(r["scene"]), r["t_end"])
        assert (r["nfev"], r["steps"], r["events"], r["status"]) == (
            res.nfev, res.steps, res.n_events, res.status)


@pytest.mark.parametrize("n", [10, 100])
def test_spheres_are_islands_solved_separately(n):
    """The cost is linear because each body's eq. 28 is solved alone: every body's
    system is 3 x 3 (one sticking contact) whatever n, and each body's state derivative
    in the n-sphere scene equals that of the same sphere alone in its own scene."""
    sc = spheres_scene(n)
    m, y = ready(sc)
    dy = m.rhs(0.0, y)
    for b in (0, n // 2, n - 1):
        assert m.solve(b, y)[2].A.shape == (3, 3)   # one sticking contact: 3 rows
        one = mf.contact.ContactScene(name="one")
        one.add_plane("ground")
        o = BODY_STATES * b
        one.add(sc.bodies[b], position=y[o:o + 3], velocity=y[o + 7:o + 10],
                omega=y[o + 10:o + 13], law=sc.pairs[b].law)
        m1, y1 = ready(one)
        np.testing.assert_array_equal(y1[:BODY_STATES], y[o:o + BODY_STATES])
        # bit-identical: the same arithmetic on the same numbers, no coupling term
        np.testing.assert_array_equal(m1.rhs(0.0, y1)[:BODY_STATES], dy[o:o + BODY_STATES])


def test_bench_rejects_unknown_pseudo_scene(capsys):
    assert main(["bench", "nosuch", "--quick"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "contacts" in err[0]
