"""vavlab.report."""
