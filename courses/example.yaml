name: example
friction: 0.5            # mu of every surface outside a zone (0.001 <= mu <= 1.5)
deviation_m: 1.0         # delta: how far the vehicle may stray from its path
walls: true              # walls on the boundary of the union of all paths' delta-corridors
paths:                   # alternatives from one start to one goal, shortest preferred
  - name: direct
    waypoints: [[0, 0], [20, 0], [20, 15]]     # metres, x-y plane
    ramps:               # on straight stretches; + climbs, - descends
      - {at_m: 6.0, length_m: 3.0, angle_rad: 0.4}
      - {at_m: 12.0, length_m: 3.0, angle_rad: -0.4}
  - name: detour
    waypoints: [[0, 0], [0, 10], [20, 10], [20, 15]]
zones:                   # optional patches of other friction
  - {friction: 0.05, polygon: [[2, -3], [10, -3], [10, 3], [2, 3]]}
