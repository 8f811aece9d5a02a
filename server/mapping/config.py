"""Mapping parameters (data/mapping.yaml), as dataclasses.

Read with the navigation config's strict builder: an unknown key or a wrong type is an error
naming the key. Its own file (it was a `mapping:` section of data/navigation.yaml, which the
navigation loader then had to skip by name)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from server.navigation.config import _build, read_yaml

DEFAULT_PATH = Path(__file__).resolve().parents[2] / "data" / "mapping.yaml"


@dataclass
class MatcherConfig:
    sigma: float = 0.04            # m: likelihood-field std dev of a scan point from the nearest wall point
    field_res: float = 0.02        # m: the field's cell (finer than the map)
    submap_radius: float = 4.0     # m: nodes this close to the robot form the real-time matcher's target
    local_span_m: float = 0.0      # m of trajectory back whose nodes may be in that target (0: every node near, old
                                   #   passes too; > 0: a revisit is matched by a loop closure, not snapped by the front end)
    window_xy: float = 0.15        # m: real-time search window (± around the odometry prediction)
    window_theta: float = 0.10     # rad
    step_xy: float = 0.025         # m: coarsest search step (halved twice, then refined)
    step_theta: float = 0.01       # rad
    levels: int = 3                # coarse-to-fine levels
    prior_xy: float = 0.25         # m: motion prior (Olson's correlative matcher): score - d²/(2 prior²)·prior_weight
    prior_theta: float = 0.25      # rad
    prior_weight: float = 0.05
    min_points: int = 8            # fewer returns than this: trust odometry
    icp_sigma: float = 0.01        # m: a return's spread about its wall line (point-to-line ICP)
    icp_max_dist: float = 0.05     # m: a return farther from every known wall point is new, not matched
    depth_spread: float = 0.0      # m: a depth virtual-laser point's own spread beyond icp_sigma (its angle bins) ...
    depth_spread_per_m: float = 0.0    # ... plus this per m of its range (the bins' error grows with it)
    cov_temperature: float = 0.01  # score units: the match's covariance from its score surface
    odom_sigma_xy: float = 0.005   # m + odom_sigma_per_m · distance: odometry's spread since the last match
    odom_sigma_theta: float = 0.003
    odom_sigma_per_m: float = 0.05
    prior_from_var: float = 0.0    # 1: the prior also carries the estimate's accumulated variance (0: the step's alone)
    prior_cap_xy: float = 0.05     # m: ... at most this std dev of it
    prior_cap_theta: float = 0.02  # rad
    heading_starts: int = 0        # ICP restarts either side of the predicted heading (0: off)
    few_min: int = 0               # a scan with this many (to min_points) returns on wall chords gets its heading from
                                   #   a search where every one must fit a known wall (0: off; icp.few_return_heading)
    few_window: float = 0.06       # rad either side of the predicted heading searched
    few_step: float = 0.002        # rad between the headings tried
    few_tol: float = 0.015         # m: a return this close to a known wall fits
    few_max_width: float = 0.02    # rad: a wider interval of fitting headings is ambiguous (one wall seen end on)
    heading_step: float = 0.026    # rad between restarts
    restart_tol: float = 0.015     # m: a return this close to a wall counts as fitting (restarts compared by it)
    restart_gain: float = 1.25     # a restart wins when it fits this many times the returns of the prediction's ...
    restart_extra: int = 5         # ... and at least this many more


@dataclass
class LoopConfig:
    search_radius: float = 1.5     # m: old nodes this close to the current estimate are candidates
    min_travel: float = 4.0        # m of trajectory between the two nodes
    submap_radius: float = 4.0     # m: old nodes this close to the new one form the old map it is matched against
    query_span_m: float = 2.5      # m of trajectory back from the new node whose returns are matched (the local submap)
    max_query_points: int = 150    # ... thinned to this many (every n-th point, by index)
    window_xy: float = 0.3         # m: loop-closure search window
    window_theta: float = 0.15     # rad
    min_score: float = 0.55        # mean likelihood of the scan points in the old submap
    min_points: int = 20
    max_std_xy: float = 0.06       # m: a closure whose score surface is wider than this is ambiguous (a corridor)
    max_offset_m: float = 0.10     # m: a match this far from the current estimate is refused: with perfect odometry
                                   #   (lab exploration) the accepted offsets above 0.1 m (12.8, 15, 20 cm) were the wrong
                                   #   closures (8-31 cm off the truth, corridors); driven routes at noise 0.03: <= 4.2 cm
    offset_sigmas: float = 3.0     # ... or, when more, this many std devs of the drift the graph expects between the two
    max_offset_cap_m: float = 0.3  # ... but never more than this (the window)
    every_nodes: int = 2           # try a closure every this many new nodes
    old_span_m: float = 0.0        # m of trajectory either side of the anchor whose nodes form the old map (one pass,
                                   #   consistent in itself like the query; 0: every old node near, from every pass)


@dataclass
class GraphConfig:
    odom_sigma_xy: float = 0.02    # m per keyframe step (scan-matched relative pose)
    odom_sigma_theta: float = 0.01
    odom_noise: float = 0.03       # odometry's random walk: std sqrt(m) in xy, sqrt(m + rad) in theta; a step's
                                   #   variance is this model's where the scans did not pin it (blind stretches),
                                   #   so a closure's correction goes where the drift was made
    scan_info_scale: float = 0.05  # the ICP's information is scaled by this (its pairs are not independent)
    loop_sigma_xy: float = 0.03
    loop_sigma_theta: float = 0.015
    huber_k: float = 1.345         # robust kernel on loop closures (a wrong closure is down-weighted)


@dataclass
class GridConfig:
    resolution: float = 0.05
    l_occ: float = 0.9             # log-odds added to a hit cell
    l_free: float = -0.4           # ... and to the cells a beam passes through
    l_min: float = -4.0
    l_max: float = 4.0
    occ_threshold: float = 0.5     # log-odds above: occupied in the saved map
    free_threshold: float = -0.35  # ... below: free; between: unknown
    pad_m: float = 5.0             # the grid grows by at least this much when a scan leaves it


@dataclass
class ExploreConfig:
    min_frontier_cells: int = 8    # frontier clusters smaller than this are noise
    goal_reach_m: float = 1.2      # a goal cell within this distance of its frontier (line of sight)
    goal_max_cost: int = 180       # costmap cost a frontier goal may have (away from walls)
    goal_sight_m: float = 0.0      # a goal with a known wall this close is preferred (0: off)
    replan_period_s: float = 2.0   # robot s between frontier re-evaluations
    gain_per_cell: float = 0.05    # m of path a frontier cell is worth
    max_goal_failures: int = 3     # a frontier that failed this often is given up (at once when reached and still there)
    progress_timeout_s: float = 20.0   # robot s without getting 0.1 m closer to the goal: a failure
    timeout_s: float = 1200.0      # robot s: give up exploring after this
    rerender_period_s: float = 15.0    # robot s: the frontiers may use a grid this old (not re-rendered after every closure)


@dataclass
class MappingConfig:
    use_laser: bool = True
    use_depth: bool = True         # the head's depth virtual laser (the paper's choice): sees door jambs and pilaster faces ahead
    depth_rate_hz: float = 10.0    # its frames per robot second asked of the backend while mapping (0: the backend's own)
    keyframe_d: float = 0.4        # m of motion between pose-graph nodes (the scans between are attached to the node)
    keyframe_a: float = 0.3        # rad
    match_min_d: float = 0.01      # scans closer than this to the last matched one are not matched
    scan_period_s: float = 0.1     # the lasers' period (lockstep holds the sim at the next scan)
    lockstep: bool = True
    max_range_insert: float = 3.0  # beams longer than this (or no return) clear free space only
    maps_dir: str = "maps"         # POST /mapping/save writes here (relative to the working dir)
    matcher: MatcherConfig = field(default_factory=MatcherConfig)
    loop: LoopConfig = field(default_factory=LoopConfig)
    graph: GraphConfig = field(default_factory=GraphConfig)
    grid: GridConfig = field(default_factory=GridConfig)
    explore: ExploreConfig = field(default_factory=ExploreConfig)

    def depth_rate(self) -> float | None:
        """The depth frame rate to ask the backend for while mapping (None: its own)."""
        return self.depth_rate_hz if self.use_depth and self.depth_rate_hz > 0 else None

    @classmethod
    def load(cls, path: str | Path | None = None) -> "MappingConfig":
        """Read the YAML (default data/mapping.yaml); missing keys keep their defaults."""
        return _build(cls, read_yaml(path, DEFAULT_PATH), "mapping")
