"""A contact scene with no planes: free flight under gravity (no contact columns)."""

from multifric.contact import CompositeBody, ContactScene, SpherePart, simulate


def test_free_fall_without_planes_matches_closed_form():
    sc = ContactScene(g=9.81, name="free")
    ball = CompositeBody([SpherePart(0.1, name="ball")], mass=1.0, inertia=(4e-3,) * 3,
                         name="ball")
    sc.add(ball, position=(1.0, 0.0, 0.0))
    r = simulate(sc, 0.2)
    assert r.status == "completed"
    assert r.gap.shape == (len(r.t), 0) and r.tau.shape == (len(r.t), 0, 3)
    # x1(t) = x1(0) - g t^2 / 2; a quadratic is integrated exactly by DOP853 up to round-off
    assert abs(r.y[-1][0] - (1.0 - 0.5 * 9.81 * r.t[-1] ** 2)) <= 1e-12
