hierarchy_mode: shifted
