"""Reading a run back from its bag: aligned arrays, headline numbers and plots (no node)."""
