servo_position_error: 1e308
servo_velocity_error: 1e308
