training: []
