"""Safety evaluation: Monte Carlo runs, near misses, COLREG scoring per encounter, the Imazu table."""
