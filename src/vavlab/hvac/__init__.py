"""vavlab.hvac."""
