"""vavlab.env."""
