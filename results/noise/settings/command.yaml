velocity_source: command
