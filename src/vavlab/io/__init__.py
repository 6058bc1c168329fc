"""vavlab.io."""
