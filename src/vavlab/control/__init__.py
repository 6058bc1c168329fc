"""vavlab.control."""
