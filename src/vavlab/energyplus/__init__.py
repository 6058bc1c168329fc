"""vavlab.energyplus."""
