"""Navigation physics.

``earth`` (WGS84 constants, radii, gravity, Earth and transport rates), ``rotation`` (Euler
angles, C_b^n, quaternions: every attitude conversion), ``geodesy`` (ECEF, local NED axes,
ENU/FLU axes, the local tangent frame), ``motion`` (the motion-model interface),
``kinematics`` (channels -> attitude, body rates, NED velocity), ``imu`` (inverse
mechanization), ``synthesis`` (truth and exact increments), ``errors`` (IMU error model),
``strapdown`` (the forward INS of ``uuvgen check``).
"""
