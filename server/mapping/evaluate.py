"""Map and trajectory quality against ground truth (tests, benchmarks): wall precision and
recall cell by cell with a one-cell tolerance over the observed area, and the absolute
trajectory error (RMSE of the node positions against the sim's true poses), and where that
error comes from (the front end's estimate when each node was made; closures against the truth)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from server.navigation.map_io import FREE, OccupancyGrid

EIGHT = np.ones((3, 3), dtype=bool)


@dataclass
class MapQuality:
    precision: float        # built wall cells within one cell of a world wall
    recall: float           # observable world wall cells with a built wall within one cell
    built_walls: int
    observable_walls: int
    observed_free_m2: float


def _resample(src: OccupancyGrid, dst: OccupancyGrid) -> np.ndarray:
    """src's cell values at dst's cell centres (-1 outside src)."""
    rows, cols = np.indices(dst.data.shape)
    xs, ys = dst.cells_to_world(rows.ravel(), cols.ravel())
    r, c = src.world_to_cells(xs, ys)
    ok = (r >= 0) & (c >= 0) & (r < src.height) & (c < src.width)
    out = np.full(rows.size, -1, dtype=np.int16)
    out[ok] = src.data[r[ok], c[ok]]
    return out.reshape(dst.data.shape)


def map_quality(built: OccupancyGrid, world: OccupancyGrid) -> MapQuality:
    """Compare on the world's cells (same frame: the built map's frame is the start pose's)."""
    b = _resample(built, world)
    w_occ = world.occupied
    w_free = world.data == FREE
    b_occ = b >= 65
    b_free = b == FREE
    near_w = ndimage.binary_dilation(w_occ, structure=EIGHT)
    near_b = ndimage.binary_dilation(b_occ, structure=EIGHT)
    precision = float((b_occ & near_w).sum() / max(b_occ.sum(), 1))
    # a world wall cell is observable when a free cell next to it was seen free
    observable = w_occ & ndimage.binary_dilation(w_free & b_free, structure=EIGHT)
    recall = float((observable & near_b).sum() / max(observable.sum(), 1))
    return MapQuality(precision, recall, int(b_occ.sum()), int(observable.sum()),
                      float(b_free.sum() * world.resolution ** 2))


def ate(trajectory: list[dict]) -> dict[str, float]:
    """RMSE / max of the estimated node positions against `true_pose` (m)."""
    pts = [(p["x"], p["y"], p["true_pose"]["x"], p["true_pose"]["y"]) for p in trajectory if p.get("true_pose")]
    if not pts:
        return {"rmse": float("nan"), "max": float("nan"), "n": 0}
    a = np.asarray(pts)
    e = np.hypot(a[:, 0] - a[:, 2], a[:, 1] - a[:, 3])
    return {"rmse": float(np.sqrt((e ** 2).mean())), "max": float(e.max()), "n": int(len(e))}


def coverage(built: OccupancyGrid, world: OccupancyGrid, start_xy: tuple[float, float], robot_radius: float = 0.3) -> float:
    """Share of the world's free space reachable from the start (by a robot of this radius)
    that the built map has as free."""
    free = world.data == FREE
    clear = ndimage.distance_transform_edt(~world.occupied & free) * world.resolution > robot_radius
    labels, _ = ndimage.label(clear, structure=EIGHT)
    r, c = world.world_to_cell(*start_xy)
    reach = labels == labels[r, c]
    reach = ndimage.binary_dilation(reach, iterations=int(round(robot_radius / world.resolution))) & free
    b = _resample(built, world)
    return float(((b == FREE) & reach).sum() / max(reach.sum(), 1))


def heading_error(a: float, b: float) -> float:
    return abs(float(np.angle(np.exp(1j * (a - b)))))


def closure_errors(nodes, loops) -> np.ndarray:
    """Per accepted closure (i, j, rel): translation (m) and heading (rad) error of its measured
    relative pose against the true one, shape (n, 2)."""
    from server.mapping.graph import relative
    out = []
    for lc in loops:
        ti, tj = nodes[lc.i].true_pose, nodes[lc.j].true_pose
        if ti is None or tj is None:
            continue
        true_rel = relative(np.asarray(ti), np.asarray(tj))
        out.append((float(np.hypot(*(np.asarray(lc.rel[:2]) - true_rel[:2]))), heading_error(lc.rel[2], true_rel[2])))
    return np.asarray(out).reshape(-1, 2)


def online_errors(nodes) -> np.ndarray:
    """Per node: position (m) and heading (rad) error of the estimate when it was made."""
    out = [(float(np.hypot(n.online[0] - n.true_pose[0], n.online[1] - n.true_pose[1])),
            heading_error(n.online[2], n.true_pose[2])) for n in nodes if n.online is not None and n.true_pose]
    return np.asarray(out).reshape(-1, 2)


def ate_by_closures(graph, nodes, tol_m: float = 0.05, tol_rad: float = np.radians(1.0)) -> dict[str, float]:
    """The ATE rmse (m) of the same pose graph re-optimised with no closures (the front end's
    chain alone), with only the closures within `tol` of the true relative pose (an oracle's
    choice), and with all (as built): which of the front end or the wrong closures makes the error."""
    from server.mapping.graph import PoseGraph
    err = closure_errors(nodes, graph.loops)
    right = [lc for lc, e in zip(graph.loops, err) if e[0] <= tol_m and e[1] <= tol_rad]
    truth = np.array([n.true_pose[:2] for n in nodes])
    start = graph.poses()
    out = {}
    for name, loops in (("none", []), ("right", right), ("all", graph.loops)):
        g = PoseGraph(graph.config)
        for k, (pose, step, var) in enumerate(graph.steps):
            g.add_node(start[k], step, var)
        for lc in loops:
            g.add_loop(lc)
        poses = g.optimise() if loops else chain(graph.steps)
        out[name] = float(np.sqrt((np.sum((poses[:, :2] - truth) ** 2, axis=1)).mean()))
    return out


def chain(steps) -> np.ndarray:
    """The poses the between factors alone give (the first pose, then every step composed)."""
    from server.mapping.graph import compose
    poses = [steps[0][0]]
    for _, step, _ in steps[1:]:
        poses.append(compose(poses[-1], step))
    return np.array(poses)


def step_errors(graph, nodes) -> np.ndarray:
    """Per between factor: translation (m) and heading (rad) error of the step against the true
    one, and its sigmas (xy, theta) as the graph weighs it, shape (n - 1, 4): a step far outside
    its sigma is a matcher failure the closures cannot bend back (blind drift is wide)."""
    from server.mapping.graph import relative
    c, out = graph.config, []
    for k in range(1, len(graph.steps)):
        _, step, var = graph.steps[k]
        t = relative(np.asarray(nodes[k - 1].true_pose), np.asarray(nodes[k].true_pose))
        out.append((float(np.hypot(*(step[:2] - t[:2]))), heading_error(step[2], t[2]),
                    float(np.sqrt(c.odom_sigma_xy ** 2 + var[0])), float(np.sqrt(c.odom_sigma_theta ** 2 + var[1]))))
    return np.asarray(out).reshape(-1, 4)


def wall_distance(points: np.ndarray, world: OccupancyGrid) -> np.ndarray:
    """Distance (m) of each map-frame point to the nearest occupied cell's square of `world`
    (the sim builds its walls from those squares): how far a sensor's returns lie off the walls."""
    from scipy.spatial import cKDTree
    rows, cols = np.nonzero(world.occupied)
    xs, ys = world.cells_to_world(rows, cols)
    centres = np.stack([xs, ys], axis=1)
    if not len(points) or not len(centres):
        return np.full(len(points), np.inf)
    _, idx = cKDTree(centres).query(points, k=min(9, len(centres)))
    off = np.maximum(np.abs(points[:, None, :] - centres[idx.reshape(len(points), -1)]) - world.resolution / 2, 0.0)
    return np.hypot(off[..., 0], off[..., 1]).min(axis=1)
