"""vavlab.building."""
