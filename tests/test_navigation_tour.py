"""The localizer on EVERY tour route, on the real pybullet sim with odometry noise 0.03: all 12
ordered department pairs driven as one chained tour (an Eulerian circuit of the four
departments, so no repositioning legs), the AMCL estimate compared with the ground truth at a
few Hz of robot time throughout, each sample taken from one sim step (odometry, truth and the
estimate for exactly that odometry). It holds because the main corridor has pilasters
(data/maps/lab_layout.yaml `fixtures`): with bare parallel walls the scan is the same all along
it and the estimate there is dead reckoning (2 of 6 tours within 10 cm). It holds on a loaded
machine because the navigator paces the sim (`controller.lockstep`): without that, at load 6-8
the control loop starved at x15 while the robot ran on with stale commands (13-16 cm)."""
from __future__ import annotations

import math
import time

import pytest

from server.backends.base import Pose2D
from server.goals import Goal
from tests.test_navigation_sim import BY_ID, session

# every ordered pair of (retail, education, tourism, healthcare) exactly once, end to end
CIRCUIT = ["retail", "education", "retail", "tourism", "retail", "healthcare", "education",
           "tourism", "education", "healthcare", "tourism", "healthcare", "retail"]
NOISE = 0.03          # the realistic level of the tracking test
TIME_SCALE = 15.0
BOUND_M = 0.10        # the bound: within 10 cm of the ground truth on every route


def noisy_tour(seed: int = 0, time_scale: float = TIME_SCALE, sample_wall_s: float = 0.01,
               timeout_wall: float = 60.0, **overrides) -> list[dict]:
    """Drive the circuit; per leg: the pair, the goal's end, the estimate errors and raw
    odometry errors sampled along it (m)."""
    first = BY_ID[CIRCUIT[0]]
    backend, nav = session(Pose2D(first["x"], first["y"], first["theta"]), noise=NOISE, time_scale=time_scale,
                           seed=seed, **overrides)
    legs = []
    try:
        for a, b in zip(CIRCUIT, CIRCUIT[1:]):
            loc = BY_ID[b]
            goal = nav.go_to_pose(Pose2D(loc["x"], loc["y"], loc["theta"]),
                                  Goal(kind="navigate", target={"location_id": b}))
            errors, odo, worst_at, trace = [], [], None, []
            stops_before, stop_at = backend.collision_count(), None
            deadline = time.monotonic() + timeout_wall
            while not goal.wait(sample_wall_s):
                assert time.monotonic() < deadline, f"{a}->{b}: goal still {goal.status} after {timeout_wall} s"
                t = backend.time()
                o, truth = backend.get_robot_position(), backend.get_true_position()
                if backend.time() != t:      # not one sim step: skip the sample
                    continue
                est = nav.localizer.pose(o)
                e = math.hypot(est.x - truth.x, est.y - truth.y)
                if not errors or e > max(errors):
                    worst_at = (round(float(truth.x), 2), round(float(truth.y), 2))
                errors.append(e)
                odo.append(math.hypot(o.x - truth.x, o.y - truth.y))
                trace.append((t, o, truth, est))
                if stop_at is None and backend.collision_count() > stops_before:
                    stop_at = (round(float(truth.x), 2), round(float(truth.y), 2), backend.last_stop_reason())
            legs.append({"pair": (a, b), "status": goal.status, "reason": goal.reason, "errors": errors,
                         "odometry": odo, "worst_at": worst_at, "robot_s": goal.as_dict().get("elapsed_s"),
                         "collisions": backend.collision_count(), "stop_at": stop_at, "trace": trace})
    finally:
        nav.shutdown()
        backend.shutdown()
    return legs


def test_circuit_covers_every_ordered_pair_once():
    pairs = list(zip(CIRCUIT, CIRCUIT[1:]))
    assert len(pairs) == 12 and len(set(pairs)) == 12 and all(a != b for a, b in pairs)
    assert set(CIRCUIT) == set(BY_ID)


@pytest.mark.timeout(300)
def test_estimate_within_10_cm_on_every_route_with_odometry_noise():
    legs = noisy_tour()
    summary = {f"{a}->{b}": (round(max(leg["errors"], default=math.nan), 3), leg["worst_at"]) for leg in legs
               for a, b in [leg["pair"]]}
    for leg in legs:
        assert leg["status"] == "succeeded", (leg["pair"], leg["reason"])
        assert len(leg["errors"]) > 20, (leg["pair"], len(leg["errors"]))   # sampled throughout
    print("max estimate error per pair (m):", summary)
    assert legs[-1]["collisions"] == 0, [(leg["pair"], leg["stop_at"]) for leg in legs if leg["stop_at"]]
    assert max(max(leg["odometry"]) for leg in legs) > 0.15   # the noise is real: odometry alone drifts
    worst = max(legs, key=lambda leg: max(leg["errors"]))
    assert max(worst["errors"]) <= BOUND_M, (worst["pair"], worst["worst_at"], summary)
