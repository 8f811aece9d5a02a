# Map building parameters (server/mapping/config.py reads this; docs/mapping.md). Every key is optional.
# Units: metres, radians, seconds (robot time). Its own file: data/navigation.yaml is the navigation stack's.
use_laser: true             # Pepper's three base lasers
use_depth: true             # also the head's depth virtual laser (the paper's choice; 160 columns, 3.5 m): it sees
                            #   door jambs and pilaster faces ahead, which pin the position along a corridor (lab ATE
                            #   ~5 cm instead of ~10); the band-only render costs ~1 ms in the sim
depth_rate_hz: 10.0         # depth frames per robot second asked of the backend while mapping: one per laser scan (the
                            #   sim's camera renders at 5 Hz otherwise; 0: the backend's own rate). With local_span_m 6,
                            #   whole-lab exploration, 5 seeds: docs/mapping.md "Sixth round"
keyframe_d: 0.4             # m of motion between pose-graph nodes (the scans in between are attached to a node:
                            #   they fill the grid but are not matched against, so matching errors add up per node)
keyframe_a: 0.3             # rad
maps_dir: maps              # POST /mapping/save and /locations/save write here (env POLINAV_MAPS_DIR overrides)
matcher:
  local_span_m: 6.0         # m of trajectory back whose nodes the real-time matcher's target may hold (0: every node
                            #   within 4 m, old passes too: a revisit snapped onto the old map at the front end's wrong
                            #   heading, and the closures then confirmed it); a revisit is the loop closures' to match
  icp_sigma: 0.01           # m: a return's spread about its wall line (map error included)
  icp_max_dist: 0.05        # m: returns farther from every known wall point are new, not matched
  depth_spread: 0.0         # m: a depth return's own spread beyond icp_sigma, constant (before the sim's fix 0.01-0.04 did
                            #   not help the driven route) ...
  depth_spread_per_m: 0.0   # ... plus this per m of its range: a depth return's (and depth chord's) own spread beyond icp_sigma, so the
                            #   160 columns weigh less against the 45 laser beams -- off: driven route 8.9/11.6/3.6 ->
                            #   8.7/7.3/3.6 cm at 0.005 (chosen on those 3 seeds), exploration not measured (eighth round)
  few_min: 0                # a scan with this many (up to min_points) returns on walls gets the heading at which every
                            #   one fits a known wall (one on a wall the map lacks vetoes it) -- off: a turn in the education
                            #   room's middle holds 0.07-0.18 of the odometry's heading error at 3 (0.08-1.29 without),
                            #   the driven route is unchanged, exploration not measured (docs/mapping.md "Eighth round")
  prior_from_var: 0.0       # 1: the ICP's odometry prior also carries the estimate's accumulated variance (an EKF's
                            #   prediction; exploration noise 0.03 seed 0, 200 robot s: ATE 30 -> 12 cm) -- off: it
                            #   breaks the Nav2 depot's spin + 2 m (wall precision 0.92 -> 0.60, ATE 2.1 -> 4.8 cm;
                            #   capped at 5 cm / 0.02 rad still 0.60), docs/mapping.md
  heading_starts: 0         # ICP also restarted this many heading_steps (1.5 deg) either side of the prediction, a
                            #   restart taken when clearly more returns fit their walls -- off: the Nav2 depot gains on 2 of
                            #   3 seeds (ATE 2.1/7.7/7.0 -> 2.8/1.9/2.9 cm) but the driven lab route's seed 2 loses
                            #   (3.6 -> 4.5 cm), exploration is within its seed-to-seed spread, and ICP costs 2x
graph:
  odom_noise: 0.03          # odometry random walk (std per sqrt(m); theta per sqrt(m + rad)): the motion model of the
                            #   accumulated variance above and of the steps' between factors where the scans saw
                            #   little; the sim's --odom-noise 0.03 (calibrate it for a real robot)
loop:
  search_radius: 1.5        # m: old nodes this close to the estimate are loop-closure candidates
  min_travel: 4.0           # m of trajectory between the two
  min_score: 0.55           # mean likelihood of the scan in the old submap
  max_std_xy: 0.06          # m: wider score surfaces (a corridor) are ambiguous: refused
  max_offset_m: 0.10        # m: a match farther than this from the current estimate is refused (a sliding match)
  old_span_m: 0.0           # m of trajectory either side of the anchor whose nodes are the old map matched against (its
                            #   own pass; 0: every old node near, from every pass -- then a revisit that snapped off is
                            #   old map too and later closures confirm it: exploration, 200 robot s, seeds 0-3, 4 m:
                            #   ATE 37.9/19.6/10.0/5.0 -> 12.9/19.6/6.6/9.6 cm; driven route and depot unchanged; whole lab,
                            #   seeds 0-4: ATE median 18.0 -> 18.3 cm, worst 67.1 -> 54.2, coverage median 95.0 -> 95.2 %:
                            #   off by the rule set before measuring, docs/mapping.md "Fifth round")
explore:
  replan_period_s: 2.0      # robot s between frontier re-evaluations
  rerender_period_s: 15.0   # robot s: the frontiers may use a grid re-rendered this long ago (a re-render is O(all scans))
  goal_reach_m: 1.2         # a frontier goal lies within this of its frontier, in line of sight
  goal_sight_m: 2.5         # a goal cell with a known wall this close is preferred (coastal: in a big room's open
                            #   middle the 3 m lasers see nothing and the estimate follows the odometry); a frontier
                            #   with no such cell keeps its nearest goal (noise 0.03, seed 0, 200 robot s, before
                            #   the variance prior: ATE 30 -> 16 cm)
