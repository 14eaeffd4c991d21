training: &a [*a]
