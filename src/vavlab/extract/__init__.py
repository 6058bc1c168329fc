"""vavlab.extract."""
