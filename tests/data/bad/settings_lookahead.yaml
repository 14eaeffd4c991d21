limit_margin_lookahead: 11
