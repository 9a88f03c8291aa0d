# Boston Dynamics Atlas as in Fallon et al. 2015 (DESIGN.md §4). Step limits are Drake's
# Atlas footstep-planner defaults.
robot:
  name: atlas
  foot:
    sole_length_m: 0.25
    sole_width_m: 0.15
    contact_length_m: 0.21
    contact_width_m: 0.11
  step:
    forward_nominal_m: 0.25
    forward_max_m: 0.35
    backward_max_m: 0.20
    width_min_m: 0.18
    width_nominal_m: 0.26
    width_max_m: 0.38
    yaw_outward_max_rad: 0.39269908169872414  # pi/8
    yaw_inward_max_rad: 0.01
    step_up_max_m: 0.25
    step_down_max_m: 0.25
    max_steps_per_plan: 10
  gait:
    swing_duration_s: 1.0
    double_support_duration_s: 0.4
    swing_height_m: 0.10
