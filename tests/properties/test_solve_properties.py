"""Properties of one solve of the unified system (eq. 28) at random valid states.

Each example builds a random body (ellipsoid or sphere, products of inertia,
mass centre off the surface centre), a random orientation and angular
velocity, and either the rolling velocity (sticking) or a random slip.
These are fast: a handful of solves per example.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, event, given, target
from hypothesis import strategies as st

from multifric.laws import Continuous, TwoPhase
from multifric.laws.base import Phase, cone_margin
from multifric.system import FORMULATIONS, ContactView, UnifiedSystem

from prop_helpers import (accel_scale, bodies, contact_velocity, fl, flow_derivative, friction,
                          ill_conditioned_bodies, omegas, one_body_scene, rotate_about_normal, solve_or_reject, state,
                          unit_quaternions)

STICK = Phase("stick")


def _residual_tol(A, x, b):
    # Backward-stable LU: |A x - b| <= ~n eps |A| |x|; 1e-12 leaves 4 orders of margin.
    return 1e-12 * (np.abs(A).max() * np.abs(x).max() + np.abs(b).max()) + 1e-300


@given(data=st.data())
def test_sticking_solve_no_creep_and_cone_decides_phase(data):
    body = data.draw(bodies())
    q = data.draw(unit_quaternions())
    w = data.draw(omegas(body))
    mu_s, mu_k, eps_v = data.draw(friction())
    law = TwoPhase(mu_s, mu_k, eps_v)
    sysm, y = state(one_body_scene(body, law, q, w))
    kins, udot, tau, A, b = solve_or_reject(sysm, y, [STICK])
    kin = kins[0]
    assume(tau[0] > 0.0)
    aS = accel_scale(body, w)
    vS = float(np.linalg.norm(w)) * body.support_extent() + 1e-3

    # (1) every row of eq. (28) holds: A x = b to round-off.
    x = np.r_[udot, tau]
    assert np.abs(A @ x - b).max() <= _residual_tol(A, x, b)
    # (2) the rolling start really is rolling: tangential contact velocity 0 (1e-13 v-scale:
    #     the velocity is computed from the constraint, so only round-off remains).
    assert np.hypot(kin.v_c[1], kin.v_c[2]) <= 1e-13 * vS
    # (3) the velocity constraints hold at acceleration level, checked independently of the
    #     assembler's R terms: d/dt v_c along the flow (central difference, h = 1e-6 s) is 0
    #     in all three directions.  Tolerance 1e-6 of the acceleration scale g + w^2 L covers
    #     the O(h^2) truncation and the O(eps/h) round-off.
    dvc = flow_derivative(sysm, y, [STICK], contact_velocity(sysm))
    assert np.abs(dvc).max() <= 1e-6 * aS
    # (4) no work while rolling: dE/dt = 0 along the flow (same difference; tolerance 1e-6 of
    #     the power scale M aS vS).
    dE = flow_derivative(sysm, y, [STICK], lambda yy: sysm.energy(yy))
    assert abs(float(dE)) <= 1e-6 * body.mass * aS * vS
    # (5) the law sticks iff the required friction lies in the static cone (eq. 48); outside
    #     it starts in transition with v0 opposite the static force (eq. 49) -- breakaway.
    view = ContactView(sysm, 0.0, y, [STICK], 0, kins, tau)
    ph = law.initial_phase(view)
    margin = cone_margin(mu_s, tau)
    if margin >= 0.0:
        assert ph.name == "stick"
    else:
        assert ph.name == "transition"
        ft = math.hypot(tau[1], tau[2])
        assert abs(ph.v0[1] + tau[1] / ft) <= 1e-12 and abs(ph.v0[2] + tau[2] / ft) <= 1e-12


@given(data=st.data())
def test_slip_and_transition_forces_inside_kinetic_cone_and_dissipative(data):
    body = data.draw(bodies())
    q = data.draw(unit_quaternions())
    w = data.draw(omegas(body))
    mu_s, mu_k, eps_v = data.draw(friction())
    vS = float(np.linalg.norm(w)) * body.support_extent() + 0.1
    v23 = [data.draw(fl(-1.0, 1.0)) * vS for _ in range(2)]
    which = data.draw(st.sampled_from(["continuous", "slip", "transition"]))
    if which == "continuous":
        law, phase = Continuous(mu_k, eps_v), Phase("slip")
    else:
        law = TwoPhase(mu_s, mu_k, eps_v)
        if which == "slip":
            phase = Phase("slip")
        else:
            ang = data.draw(fl(0.0, 2 * math.pi))
            phase = Phase("transition", (0.0, math.cos(ang), math.sin(ang)))
    sysm, y = state(one_body_scene(body, law, q, w, velocity=(None, *v23)))
    kins, udot, tau, A, b = solve_or_reject(sysm, y, [phase])
    v = kins[0].v_c
    if which == "transition":
        # The transition term only makes sense for slip along the impending direction
        # (it starts at v = 0 and grows along v0); see the report for v . v0 < 0.
        assume(v[1] * phase.v0[1] + v[2] * phase.v0[2] >= 0.0)
    assume(tau[0] > 0.0)  # tau1 < 0 is loss of contact (or Painleve), tested elsewhere
    x = np.r_[udot, tau]
    assert np.abs(A @ x - b).max() <= _residual_tol(A, x, b)
    ft = math.hypot(tau[1], tau[2])
    # |F_t| <= mu_k tau1: the factor (v + eps v0)/(|v| + eps) has norm <= 1; 1e-12 relative
    # slack for the solve's round-off.
    assert ft <= mu_k * tau[0] * (1 + 1e-12) + 1e-12 * tau[0]
    # friction never does positive work: F_t . v_slip <= 0 (round-off slack 1e-12 |F||v|).
    power = tau[1] * v[1] + tau[2] * v[2]
    assert power <= 1e-12 * (ft * math.hypot(v[1], v[2]) + 1e-300)
    # the normal constraint (25) holds at acceleration level while slipping (independent
    # central difference of v_c . n1; tolerance as in the sticking test).
    aS = accel_scale(body, w)
    dvc = flow_derivative(sysm, y, [phase], contact_velocity(sysm))
    assert abs(dvc[0]) <= 1e-6 * (aS + vS**2 / body.support_extent())
    # only friction does work: dE/dt = F_t . v_slip (= -dE_diss/dt), relative 1e-6.
    dE = float(flow_derivative(sysm, y, [phase], lambda yy: sysm.energy(yy)))
    assert abs(dE - power) <= 1e-6 * body.mass * (aS + vS**2 / body.support_extent()) * vS


@given(data=st.data())
def test_solve_matches_lapack_on_ill_conditioned_states(data):
    """Both formulations' solves satisfy eq. (28) row by row and equal LAPACK's.

    The states are built to be ill-conditioned (prop_helpers.ill_conditioned_bodies:
    extreme mass and inertia ratios, needle / pancake ellipsoids, offsets near the
    limit; cond(A) from ~1e1 to ~1e13, pushed up by hypothesis.target).  The
    reference is numpy's LAPACK solve of the assembled A x = b -- a different algorithm from the kernel's Kane
    (stick) / tau2, tau3 elimination (slip) reductions and its own Gaussian
    elimination ("unified") -- so a wrong reduction, pivot or row fails here.
    """
    body = data.draw(ill_conditioned_bodies())
    q = data.draw(unit_quaternions())
    w = data.draw(omegas(body))
    mu_s, mu_k, eps_v = data.draw(friction())
    which = data.draw(st.sampled_from(["stick", "slip", "transition", "continuous"]))
    vS = float(np.linalg.norm(w)) * body.support_extent() + 0.1
    velocity = None
    if which != "stick":
        velocity = (None, *(data.draw(fl(-1.0, 1.0)) * vS for _ in range(2)))
    if which == "continuous":
        law, phase = Continuous(mu_k, eps_v), Phase("slip")
    elif which == "transition":
        ang = data.draw(fl(0.0, 2 * math.pi))
        law, phase = TwoPhase(mu_s, mu_k, eps_v), Phase("transition",
                                                         (0.0, math.cos(ang), math.sin(ang)))
    else:
        law, phase = TwoPhase(mu_s, mu_k, eps_v), Phase(which)
    scene = one_body_scene(body, law, q, w, velocity=velocity)
    sysm, y = state(scene)
    kins = sysm.kinematics(y)
    A, b = sysm.assemble(y, kins, [phase])
    x_ref = np.linalg.solve(A, b)
    cond = float(np.linalg.cond(A))
    target(math.log10(cond), label="log10 cond(A)")
    event(f"cond(A) 1e{int(math.log10(cond))}")
    eps = np.finfo(float).eps
    for form in FORMULATIONS:
        s2 = UnifiedSystem(scene, formulation=form)
        udot, tau = s2.solve(s2.kinematics(y), [phase], y)
        x = np.r_[udot, tau]
        r = np.abs(A @ x - b)
        # (1) normwise backward error: ||A x - b|| <= c n eps (||A|| ||x|| + ||b||) for
        #     a stable solve whatever the conditioning; measured <= 0.64 eps over 1500
        #     examples (both forms, every phase); c n = 100.
        scale = np.abs(A).sum(axis=1).max() * np.abs(x).max() + np.abs(b).max()
        assert r.max() <= 100 * eps * scale, (form, r.max() / scale)
        # (2) forward error against LAPACK: each solve's is <= ~n eps cond(A)
        #     (normwise), so the difference is <= 2 n eps cond(A) = 18 eps cond(A);
        #     measured <= 0.61 eps cond(A) over 1500 examples.
        err = np.abs(x - x_ref).max() / np.abs(x_ref).max()
        assert err <= 18 * eps * cond, (form, err, cond)
        # (3) every row to round-off relative to the condition number, in its own
        #     units: |r_i| <= sum_j |A_ij| |dx_j| <= n max_j |A_ij| * 2 n eps cond |x|,
        #     so row i's residual over max_j |A_ij| |x| is <= 2 n^2 eps cond(A).  This
        #     checks the small rows (inertia ~1e-6 kg m^2) that (1) scales away.
        row = r / (np.abs(A).max(axis=1) * np.abs(x).max() + np.abs(b) + 1e-300)
        assert row.max() <= 2 * 81 * eps * max(cond, 1.0), (form, row.max(), cond)


@given(data=st.data())
def test_solve_invariant_under_rotation_about_plane_normal(data):
    body = data.draw(bodies())
    q = data.draw(unit_quaternions())
    w = data.draw(omegas(body))
    mu_s, mu_k, eps_v = data.draw(friction())
    psi = data.draw(fl(-math.pi, math.pi))
    vS = float(np.linalg.norm(w)) * body.support_extent() + 0.1
    v23 = [data.draw(fl(-1.0, 1.0)) * vS for _ in range(2)]
    phase = data.draw(st.sampled_from([Phase("stick"), Phase("slip")]))
    law = TwoPhase(mu_s, mu_k, eps_v)
    sysm, y = state(one_body_scene(body, law, q, w, velocity=(None, *v23)))
    y2, R = rotate_about_normal(y, psi)
    from multifric.rotation import quat_to_C
    assert np.abs(quat_to_C(y2[:4]) - R @ quat_to_C(y[:4])).max() <= 1e-14
    k1, ud1, t1, _, _ = solve_or_reject(sysm, y, [phase])
    k2, ud2, t2, _, _ = solve_or_reject(sysm, y2, [phase])
    F = np.abs(t1).max() + body.mass * 9.81
    # scalars unchanged, vectors rotated; 1e-9 relative (round-off of a rotated solve).
    assert abs(t2[0] - t1[0]) <= 1e-9 * F
    assert np.abs(t2 - R @ t1).max() <= 1e-9 * F
    a = np.abs(ud1).max() + 9.81
    assert np.abs(ud2[:3] - ud1[:3]).max() <= 1e-9 * a
    assert np.abs(ud2[3:] - R @ ud1[3:]).max() <= 1e-9 * a
    E1, E2 = sysm.energy(y), sysm.energy(y2)
    assert abs(E2 - E1) <= 1e-12 * (abs(E1) + 1.0)
    assert abs(np.hypot(*k2[0].v_c[1:]) - np.hypot(*k1[0].v_c[1:])) <= 1e-12 * vS
