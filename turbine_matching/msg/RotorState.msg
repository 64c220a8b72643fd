# Rotor speed and blade azimuth estimated from the LiDAR (issue 15; turbine_matching README
# "Rotor state"). Published by the rotor stage once the turbine match is accepted.
Header header                      # stamp: the instant the azimuth refers to; frame_id: the turbine frame
bool valid                         # false until an estimate meets the stated accuracy
float64 angular_velocity_rad_s     # about the rotor axis (+x of the rotor, out of the front face),
                                   # right-hand rule: a rotor turning clockwise seen from the front is negative
float64 rpm                        # |angular_velocity| in revolutions per minute
float64 blade_azimuth_rad          # in [0, 2*pi/3): azimuth of the blades modulo 120 deg at header.stamp,
                                   # measured about +x of the rotor from the rotor plane's "up" (the
                                   # projection of the turbine +z on the rotor plane)
float64 angular_velocity_std_rad_s
float64 blade_azimuth_std_rad
uint32 blade_observations          # blade sightings used by the current estimate
