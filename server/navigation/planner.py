"""Global planner: the cheapest 8-connected route on the costmap, then waypoints.

The search is scikit-image's compiled Dijkstra (`MCP_Geometric`, stopped as soon as the goal
is settled); each step costs length × the mean of the two cells' traversal costs, where a
cell's traversal cost grows with its inflation cost, so routes keep clear of walls and run
through the middle of doorways. `astar_python` is the same search in plain Python (heapq),
kept as the benchmark baseline and as the optimality reference in tests. Maps larger than
`max_cells` are planned on a max-pooled (conservative) copy, with a fall-back to full
resolution if the coarse copy has no route."""
from __future__ import annotations

import heapq
import math
import threading
import time
from dataclasses import dataclass, field

import numpy as np
from skimage.graph import MCP_Geometric

from server.navigation.config import PlannerConfig
from server.navigation.costmap import INSCRIBED, LETHAL, Costmap


class NoPath(Exception):
    """No route to the goal; `.reason` is a sentence a person understands."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


@dataclass
class Plan:
    path: list[tuple[float, float]]          # smoothed waypoints, start first, goal last
    length_m: float
    planning_ms: float
    cost: float = 0.0                        # accumulated traversal cost of the grid route
    cells: int = 0                           # grid cells on the raw route
    coarsening: int = 1
    extra: dict = field(default_factory=dict)


def traversal_costs(cost: np.ndarray, config: PlannerConfig, blind: np.ndarray | None = None) -> np.ndarray:
    """Per-cell cost per metre; inf where the robot's centre may not go (>= inscribed).
    `blind` (0..100, see `blindness`) adds the coastal-navigation term."""
    out = config.neutral_cost + config.cost_factor * (cost.astype(np.float64) / 252.0)
    if blind is not None and config.coastal_cost > 0:
        out += config.coastal_cost * (blind.astype(np.float64) / 100.0)
    out[cost >= INSCRIBED] = np.inf
    return out


def blindness(static_dist_m: np.ndarray, config: PlannerConfig) -> np.ndarray:
    """Coastal navigation (uint8, 0..100): how far a cell is beyond the lasers' view of the
    map's walls. Pepper's lasers reach 3 m; where no wall is within ~2.5 m the localizer has
    nothing to see and follows odometry, so routes that keep a wall in view stay localized."""
    ramp = max(config.coastal_ramp, 1e-3)
    return (100.0 * np.clip((static_dist_m - config.coastal_range) / ramp, 0.0, 1.0)).astype(np.uint8)


def coarsen(cost: np.ndarray, factor: int) -> np.ndarray:
    """Max-pool cost by `factor` (the pessimistic cell wins), padding with lethal."""
    h, w = cost.shape
    hp, wp = -(-h // factor) * factor, -(-w // factor) * factor
    padded = np.full((hp, wp), LETHAL, dtype=cost.dtype)
    padded[:h, :w] = cost
    return padded.reshape(hp // factor, factor, wp // factor, factor).max(axis=(1, 3))


class GlobalPlanner:
    def __init__(self, config: PlannerConfig | None = None) -> None:
        self.config = config or PlannerConfig()
        # per (costmap, version, factor): the traversal-cost array and its MCP graph, built once
        # per costmap change (building the graph is ~1/3 of a search on the lab map)
        self._cache: dict[tuple[int, int, int], tuple[np.ndarray, MCP_Geometric]] = {}
        self._search_lock = threading.Lock()   # an MCP object holds its search state
        self._blind: tuple[int, np.ndarray] | None = None   # per costmap: its static blindness

    def blindness(self, costmap: Costmap) -> np.ndarray | None:
        """The costmap's coastal term (static walls only; computed once per costmap), or None."""
        if self.config.coastal_cost <= 0:
            return None
        cached = self._blind
        if cached is None or cached[0] != id(costmap):
            cached = self._blind = (id(costmap), blindness(costmap.static_dist, self.config))
        return cached[1]

    def _entry(self, costmap: Costmap, cost: np.ndarray, factor: int) -> tuple[np.ndarray, MCP_Geometric]:
        key = (id(costmap), costmap.version if cost is costmap.cost else -id(cost), factor)
        entry = self._cache.get(key)
        if entry is None:
            src = cost if factor == 1 else coarsen(cost, factor)
            blind = self.blindness(costmap)
            if blind is not None and factor > 1:
                blind = coarsen(blind, factor)
            costs = traversal_costs(src, self.config, blind)
            entry = (costs, MCP_Geometric(costs, fully_connected=True))
            if len(self._cache) >= 4:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = entry
        return entry

    def _costs(self, costmap: Costmap, cost: np.ndarray, factor: int) -> np.ndarray:
        return self._entry(costmap, cost, factor)[0]

    def plan(self, costmap: Costmap, start: tuple[float, float], goal: tuple[float, float]) -> Plan:
        """Plan from start to goal (map frame, metres); raises NoPath at once when impossible."""
        t0 = time.perf_counter()
        cost = costmap.cost  # one consistent snapshot
        grid = costmap.grid
        if not all(math.isfinite(v) for v in (*goal, *start)):
            raise NoPath("the goal has no valid coordinates" if not all(map(math.isfinite, goal))
                         else "the robot's position is unknown (not a finite number)")
        g_cell = grid.world_to_cell(*goal)
        self._check_goal(costmap, cost, goal, g_cell)
        s_cell = self._start_cell(costmap, cost, start)
        labels = costmap.free_labels() if cost is costmap.cost else None
        if labels is not None and labels[s_cell] != labels[g_cell]:
            raise NoPath(f"there is no route to ({goal[0]:.2f}, {goal[1]:.2f}): the goal is in an area "
                         "the robot cannot reach from where it is (walled off or blocked)")
        factor = max(1, math.ceil(math.sqrt(cost.size / self.config.max_cells)))
        cells, total = None, math.inf
        if factor > 1:
            cells, total = self._search(*self._entry(costmap, cost, factor),
                                        (s_cell[0] // factor, s_cell[1] // factor),
                                        (g_cell[0] // factor, g_cell[1] // factor))
            if cells is not None:  # back to full-resolution cell centres, exact ends
                cells = cells * factor + (factor - 1) / 2
                cells[0], cells[-1] = s_cell, g_cell
                total *= factor
            else:
                factor = 1
        if cells is None:
            factor = 1
            cells, total = self._search(*self._entry(costmap, cost, 1), s_cell, g_cell)
        if cells is None:
            raise NoPath(f"there is no route to ({goal[0]:.2f}, {goal[1]:.2f}): every way there is "
                         "blocked by walls or obstacles")
        xs, ys = grid.cells_to_world(cells[:, 0], cells[:, 1])
        raw = np.column_stack([xs, ys])
        raw[0], raw[-1] = start, goal
        waypoints = self.simplify(costmap, cost, raw)
        length = float(np.hypot(*np.diff(waypoints, axis=0).T).sum()) if len(waypoints) > 1 else 0.0
        return Plan([(float(x), float(y)) for x, y in waypoints], length,
                    (time.perf_counter() - t0) * 1000.0, float(total), len(cells), factor)

    # --- checks ---------------------------------------------------------------------------
    @staticmethod
    def _check_goal(costmap: Costmap, cost: np.ndarray, goal: tuple[float, float], cell: tuple[int, int]) -> None:
        grid = costmap.grid
        where = f"({goal[0]:.2f}, {goal[1]:.2f})"
        if not grid.in_bounds(*cell):
            xmin, xmax, ymin, ymax = grid.extent()
            raise NoPath(f"the goal {where} is outside the map, which spans x {xmin:.1f} to {xmax:.1f} m "
                         f"and y {ymin:.1f} to {ymax:.1f} m")
        if grid.unknown[cell] and costmap.config.unknown_is_obstacle:
            raise NoPath(f"the goal {where} is in unexplored (unknown) space on the map")
        if costmap.static_lethal[cell]:
            raise NoPath(f"the goal {where} is inside a wall or an obstacle on the map")
        if cost[cell] >= LETHAL:
            raise NoPath(f"the goal {where} is occupied by an obstacle the robot sees")
        if cost[cell] >= INSCRIBED:
            raise NoPath(f"the goal {where} is too close to a wall or obstacle for the robot "
                         f"(radius {costmap.config.robot_radius:.2f} m) to stand there")

    @staticmethod
    def _start_cell(costmap: Costmap, cost: np.ndarray, start: tuple[float, float]) -> tuple[int, int]:
        """The robot's cell, or the nearest free cell within 0.5 m when it stands (by
        localization error or a new obstacle) inside the inscribed band."""
        grid = costmap.grid
        r, c = grid.world_to_cell(*start)
        if grid.in_bounds(r, c) and cost[r, c] < INSCRIBED:
            return r, c
        n = int(math.ceil(0.5 / grid.resolution))
        r0, c0 = max(r - n, 0), max(c - n, 0)
        win = cost[r0:r + n + 1, c0:c + n + 1]
        if win.size:
            rr, cc = np.nonzero(win < INSCRIBED)
            if rr.size:
                k = int(np.argmin((rr + r0 - r) ** 2 + (cc + c0 - c) ** 2))
                return int(rr[k] + r0), int(cc[k] + c0)
        raise NoPath("the robot is boxed in: there is no free space around it to start from")

    def _search(self, costs: np.ndarray, mcp: MCP_Geometric | tuple[int, int], s: tuple[int, int],
                g: tuple[int, int] | None = None):
        """Cheapest route s -> g: (cells as an (n, 2) float array, total cost) or (None, inf).
        Also callable as `_search(costs, s, g)` (a fresh graph), as tests and the benchmark do."""
        if g is None:  # _search(costs, s, g)
            mcp, s, g = MCP_Geometric(costs, fully_connected=True), mcp, s  # type: ignore[assignment]
        if not (np.isfinite(costs[s]) and np.isfinite(costs[g])):
            return None, math.inf
        with self._search_lock:
            cum, _ = mcp.find_costs([s], [g], find_all_ends=False)   # stops once the goal is settled
            if not np.isfinite(cum[g]):
                return None, math.inf
            return np.asarray(mcp.traceback(g), dtype=np.float64), float(cum[g])

    # --- waypoints ----------------------------------------------------------------------
    def _limit(self, route_max: int) -> int:
        """Highest cost a shortcut may cross: the replaced stretch's own maximum + the margin,
        but not above `los_max_cost` unless the grid route itself goes there (a doorway) —
        the shortcut keeps a clearance above the inscribed radius for localization error."""
        c = self.config
        return min(route_max + c.los_cost_margin, max(route_max, c.los_max_cost), INSCRIBED - 1)

    def simplify(self, costmap: Costmap, cost: np.ndarray, raw: np.ndarray) -> np.ndarray:
        """Line-of-sight pruning (a shortcut may not be costlier than the stretch of route it
        replaces, + a margin) followed by checked Chaikin smoothing."""
        if len(raw) <= 2:
            return raw
        grid = costmap.grid
        per_point = costmap.cells_cost(*grid.world_to_cells(raw[:, 0], raw[:, 1]), cost=cost).astype(int)
        # fractional cell coordinates of the route (inside the map), so a line-of-sight check is
        # a handful of numpy operations on its samples, not a general polyline query
        ox, oy, yaw = grid.origin
        dx, dy = raw[:, 0] - ox, raw[:, 1] - oy
        if yaw:
            cy_, sy_ = math.cos(-yaw), math.sin(-yaw)
            dx, dy = cy_ * dx - sy_ * dy, sy_ * dx + cy_ * dy
        fr, fc = dy / grid.resolution, dx / grid.resolution
        h, w = cost.shape
        flat = cost.ravel()
        # coastal navigation: a shortcut may not leave the walls' view more than its route does
        blind = self.blindness(costmap)
        margin = int(round(100 * self.config.coastal_margin / max(self.config.coastal_ramp, 1e-3)))
        bflat = blind.ravel() if blind is not None else None
        per_blind = (costmap.cells_cost(*grid.world_to_cells(raw[:, 0], raw[:, 1]), cost=blind).astype(int)
                     if blind is not None else None)

        def ok(i: int, j: int) -> bool:
            limit = self._limit(int(per_point[i:j + 1].max()))
            n = int(math.ceil(2.0 * math.hypot(fr[j] - fr[i], fc[j] - fc[i]))) + 1
            t = np.linspace(0.0, 1.0, n + 1)
            rows = np.clip((fr[i] + t * (fr[j] - fr[i])).astype(np.int64), 0, h - 1)
            cols = np.clip((fc[i] + t * (fc[j] - fc[i])).astype(np.int64), 0, w - 1)
            cells = rows * w + cols
            if bflat is not None and int(bflat[cells].max()) > int(per_blind[i:j + 1].max()) + margin:
                return False
            return int(flat[cells].max()) <= limit

        keep = [0]
        i, n = 0, len(raw)
        while i < n - 1:
            step, j = 1, i + 1  # exponential probe, then bisect to the farthest visible point
            while i + step < n and ok(i, i + step):
                j = i + step
                step *= 2
            lo, hi = j, min(i + step, n - 1)
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if ok(i, mid):
                    lo = mid
                else:
                    hi = mid
            if hi != lo and ok(i, hi):
                lo = hi
            keep.append(lo)
            i = lo
        pts = raw[keep]
        limit = self._limit(int(per_point.max()))
        for _ in range(self.config.smoothing_iterations):
            if len(pts) < 3:
                break
            a, b = pts[:-1], pts[1:]
            cut = np.empty((2 * len(a), 2))
            cut[0::2], cut[1::2] = 0.75 * a + 0.25 * b, 0.25 * a + 0.75 * b
            cand = np.vstack([pts[:1], cut[1:-1], pts[-1:]])
            if int(costmap.segment_costs(cand, cost).max()) > limit:
                break
            if blind is not None and int(costmap.segment_costs(cand, blind).max()) > int(per_blind.max()) + margin:
                break
            pts = cand
        return pts


def astar_python(costs: np.ndarray, s: tuple[int, int], g: tuple[int, int]):
    """Plain-Python 8-connected A* with MCP_Geometric's edge cost (length × mean cell cost);
    returns (cells, total) or (None, inf). Admissible heuristic: Euclidean × min cell cost."""
    h, w = costs.shape
    finite = costs[np.isfinite(costs)]
    cmin = float(finite.min()) if finite.size else 1.0
    flat = costs.ravel().tolist()
    gr, gc = g
    start, goal = s[0] * w + s[1], gr * w + gc
    if not (math.isfinite(flat[start]) and math.isfinite(flat[goal])):
        return None, math.inf
    moves = [(dr, dc, math.hypot(dr, dc)) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]
    best = {start: 0.0}
    parent = {start: -1}
    heap = [(cmin * math.hypot(s[0] - gr, s[1] - gc), 0.0, start)]
    closed = set()
    while heap:
        _, gcost, cur = heapq.heappop(heap)
        if cur in closed:
            continue
        if cur == goal:
            cells = []
            while cur != -1:
                cells.append(divmod(cur, w))
                cur = parent[cur]
            return cells[::-1], gcost
        closed.add(cur)
        r, c = divmod(cur, w)
        ccur = flat[cur]
        for dr, dc, dist in moves:
            nr, nc = r + dr, c + dc
            if not (0 <= nr < h and 0 <= nc < w):
                continue
            nxt = nr * w + nc
            cn = flat[nxt]
            if cn == math.inf or nxt in closed:
                continue
            ng = gcost + dist * 0.5 * (ccur + cn)
            if ng < best.get(nxt, math.inf):
                best[nxt] = ng
                parent[nxt] = cur
                heapq.heappush(heap, (ng + cmin * math.hypot(nr - gr, nc - gc), ng, nxt))
    return None, math.inf
