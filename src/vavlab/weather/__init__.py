"""vavlab.weather."""
