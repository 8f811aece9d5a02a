"""Navigation goals and plans, over the Navigator (server/navigation). Goals of both kinds
(navigate, move_to) share one id space, so GET/DELETE /navigation/goals/{id} works for both."""
from __future__ import annotations

from typing import Any

from flask import Blueprint

from server.backends.base import Pose2D
from server.errors import ApiError
from server.routes import PREFIX, Runtime, answer, parse_body, parse_query, runtime
from server.schemas import GoalResponse, NavigationGoalRequest, PlanQuery, PlanResponse

bp = Blueprint("navigation", __name__, url_prefix=PREFIX)


def _navigator(rt: Runtime) -> Any:
    if rt.navigator is None:
        raise ApiError(503, "navigation_unavailable", "Navigation is not available on this server.")
    return rt.navigator


def _is_no_path(exc: Exception) -> bool:
    return any(cls.__name__ == "NoPath" for cls in type(exc).__mro__)


def _target(rt: Runtime, body: NavigationGoalRequest) -> tuple[Pose2D, dict[str, Any]]:
    """The goal pose in the map frame, from a location id or from x/y/theta."""
    if body.location_id is not None:
        loc = rt.locations.locations.get(body.location_id)
        if loc is None:
            known = ", ".join(rt.locations.locations) or "none"
            raise ApiError(404, "unknown_location", f"There is no location '{body.location_id}' (known: {known}).",
                           "location_id")
        return Pose2D(loc.x, loc.y, loc.theta), {"location_id": loc.id, "x": loc.x, "y": loc.y, "theta": loc.theta}
    theta = body.theta if body.theta is not None else 0.0
    return Pose2D(body.x, body.y, theta), {"x": body.x, "y": body.y, "theta": theta}


def _no_path(exc: Exception) -> ApiError:
    reason = (getattr(exc, "reason", None) or str(exc) or "no path to the goal").rstrip(". ")
    return ApiError(409, "no_path", f"No path to the goal: {reason}.")


@bp.post("/navigation/goals")
def create_goal():
    body = parse_body(NavigationGoalRequest)
    rt = runtime()
    _navigator(rt)
    pose, target = _target(rt, body)
    try:
        goal = rt.motion.navigate(pose, target)
    except Exception as exc:
        if _is_no_path(exc):
            raise _no_path(exc) from None
        raise
    return answer(GoalResponse, goal.as_dict(), 202)


@bp.get("/navigation/goals/current")
def current_goal():
    goal = runtime().motion.active_goal()
    if goal is None:
        raise ApiError(404, "no_active_goal", "No goal is active.")
    return answer(GoalResponse, goal.as_dict())


@bp.get("/navigation/goals/<goal_id>")
def get_goal(goal_id: str):
    goal = runtime().motion.get_goal(goal_id)
    if goal is None:
        raise ApiError(404, "unknown_goal", f"There is no goal '{goal_id[:64]}'.")
    return answer(GoalResponse, goal.as_dict())


@bp.delete("/navigation/goals/<goal_id>")
def cancel_goal(goal_id: str):
    goal = runtime().motion.cancel(goal_id, "canceled by the client (DELETE)")
    if goal is None:
        raise ApiError(404, "unknown_goal", f"There is no goal '{goal_id[:64]}'.")
    return answer(GoalResponse, goal.as_dict())


@bp.get("/navigation/plan")
def plan():
    query = parse_query(PlanQuery)
    rt = runtime()
    nav = _navigator(rt)
    pose, _ = _target(rt, query)
    try:
        result = nav.plan(pose)
    except Exception as exc:
        if _is_no_path(exc):
            raise _no_path(exc) from None
        raise
    return answer(PlanResponse, {"path": [list(map(float, p)) for p in result.path],
                                 "length_m": float(result.length_m), "planning_ms": float(result.planning_ms)})
