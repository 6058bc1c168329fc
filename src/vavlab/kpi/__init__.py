"""vavlab.kpi."""
