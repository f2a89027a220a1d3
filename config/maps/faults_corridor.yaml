# faults_corridor is corridor_two_turns' world with fault events: the same map image.
image: corridor_two_turns.pgm
resolution: 0.05
origin: [-3.95, -2.65, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
