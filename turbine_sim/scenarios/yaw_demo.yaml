# The demo's yawing nacelle (issue 12.5, launch/demo.launch nacelle_yaw:=true): the paper flight
# and turbine; the nacelle yaws 20 deg at 1 deg/s. The demo starts the motion halfway through the
# inspection (sim_node ~nacelle_yaw_on_request + ~start_nacelle_yaw, called by the mission node);
# in a bag (make_bag) it starts at nacelle_yaw_start_s.
base: paper_os1_64
name: yaw_demo
turbine:
  nacelle_yaw_start_s: 60.0      # s after the start (bags only; the live demo starts it on request)
  nacelle_yaw_rate_deg_s: 1.0    # deg/s
  nacelle_yaw_total_deg: 20.0    # deg, + = counter-clockwise seen from above
