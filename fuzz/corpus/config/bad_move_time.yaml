experiment: {period: 0.05}
reactive: {move_time: 0.01}
