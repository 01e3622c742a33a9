"""k:1 forced Ginzburg-Landau patterns."""
