"""The world the robot lives in: locations, the map (JSON and PNG), and the sim-only
obstacle routes (404 not_supported on a real robot)."""
from __future__ import annotations

from typing import Any

from flask import Blueprint, Response

from server.errors import ApiError
from server.routes import PREFIX, answer, parse_body, runtime
from server.schemas import (DeletedResponse, LocationOut, LocationsResponse, MapResponse, ObstacleOut,
                            ObstacleRequest, ObstaclesResponse)

bp = Blueprint("world", __name__, url_prefix=PREFIX)


def _locations() -> list[dict[str, Any]]:
    return [loc.as_dict() for loc in runtime().locations.locations.values()]


@bp.get("/locations")
def list_locations():
    return answer(LocationsResponse, {"locations": _locations()})


@bp.get("/locations/<loc_id>")
def get_location(loc_id: str):
    loc = runtime().locations.locations.get(loc_id)
    if loc is None:
        raise ApiError(404, "unknown_location", f"There is no location '{loc_id[:64]}'.")
    return answer(LocationOut, loc.as_dict())


def _grid():
    grid = runtime().grid
    if grid is None:
        raise ApiError(404, "no_map", "This server runs without a map.")
    return grid


@bp.get("/map")
def get_map():
    grid = _grid()
    return answer(MapResponse, {"resolution": grid.resolution, "width": grid.width, "height": grid.height,
                                "origin": [float(v) for v in grid.origin], "locations": _locations()})


@bp.get("/map.png")
def get_map_png():
    rt = runtime()
    grid = _grid()
    try:
        from server.navigation.render import render_map_png
    except ImportError:
        raise ApiError(503, "not_available", "Map rendering is not available on this server.") from None
    goal = rt.motion.active_goal()
    path = goal.as_dict()["path"] if goal is not None else []
    nav = rt.navigator
    pose = nav.get_pose() if nav is not None else rt.backend.get_robot_position()
    scan = getattr(nav, "last_scan", None) if nav is not None else None
    png = render_map_png(grid, _locations(), pose, path, scan_points=(scan, pose) if scan is not None else None,
                         costmap=nav.costmap() if nav is not None else None)
    return Response(png, mimetype="image/png")


def _sim():
    backend = runtime().backend
    if not callable(getattr(backend, "add_box", None)):
        raise ApiError(404, "not_supported", f"Obstacles can only be placed in the simulator, not on '{backend.name}'.")
    return backend


def _box(box: Any) -> dict[str, Any]:
    if isinstance(box, dict):
        return {k: box[k] for k in ("id", "x", "y", "size_x", "size_y")} | {"id": str(box["id"])}
    return {"id": str(box.id), "x": box.x, "y": box.y, "size_x": box.size_x, "size_y": box.size_y}


@bp.post("/sim/obstacles")
def add_obstacle():
    sim = _sim()
    body = parse_body(ObstacleRequest)
    box_id = sim.add_box(body.x, body.y, body.size_x, body.size_y)
    return answer(ObstacleOut, {"id": str(box_id), "x": body.x, "y": body.y,
                                "size_x": body.size_x, "size_y": body.size_y}, 201)


@bp.get("/sim/obstacles")
def list_obstacles():
    return answer(ObstaclesResponse, {"obstacles": [_box(b) for b in _sim().boxes()]})


@bp.delete("/sim/obstacles/<box_id>")
def delete_obstacle(box_id: str):
    sim = _sim()
    known = {str(_box(b)["id"]): (b["id"] if isinstance(b, dict) else b.id) for b in sim.boxes()}
    if box_id not in known:
        raise ApiError(404, "unknown_obstacle", f"There is no obstacle '{box_id[:64]}'.")
    sim.remove_box(known[box_id])
    return answer(DeletedResponse, {"deleted": True, "id": box_id})
