position_tolerance: .nan
