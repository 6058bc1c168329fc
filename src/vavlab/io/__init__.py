"""Result files (atomic writes) and run metadata."""
