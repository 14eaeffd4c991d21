velocity_source: measured
